description: push at the pelvis, 0.2 s, recovered by balancing alone
duration: 5.0
pushes:
  - body: pelvis
    point: [0,0,0]
    force: [0,-100,0]
    start: 1.0
    duration: 0.2
expect:
  recovered: true
  steps: 0
