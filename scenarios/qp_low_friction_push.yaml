description: >
  A floor with mu = 0.3 (wet tiles) and a side push at the pelvis, 100 N for 0.2 s. Both
  distributions keep every force inside its friction cone: the QP by its friction rows,
  the closed form because eq. (15) shares the horizontal GAF in proportion to the normal
  forces, so that each point's force is parallel to the GAF (|f_t| / f_z at most 0.09
  here, the GAF's own).
duration: 4.0
floor:
  friction: 0.3
pushes:
  - body: pelvis
    force: [0.0, -100.0, 0.0]
    start: 1.0
    duration: 0.2
controller:
  stepping:
    enabled: false
expect:
  recovered: true
  steps: 0
