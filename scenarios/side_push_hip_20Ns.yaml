description: >
  Side push at the hip (the paper's Fig. 11): 100 N to the right for 0.2 s (20 N s) at the
  pelvis. Recovered by balancing alone.
duration: 5.0
pushes:
  - body: pelvis
    point: [0.0, 0.0, 0.0]
    force: [0.0, -100.0, 0.0]
    start: 1.0
    duration: 0.2
expect:
  recovered: true
  steps: 0
