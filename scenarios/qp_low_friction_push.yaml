description: >
  A floor with mu = 0.3 (wet tiles) and a side push at the pelvis, 100 N for 0.2 s. The
  closed form splits the horizontal force equally over the points (eqs. 13-15 know no
  friction), so the unloading foot is asked for more tangential force than friction allows;
  the QP keeps every force inside its friction cone.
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
