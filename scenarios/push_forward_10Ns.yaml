description: push at the torso, 0.2 s, recovered by balancing alone
duration: 5.0
pushes:
  - body: torso
    point: [0,0,0.1]
    force: [50,0,0]
    start: 1.0
    duration: 0.2
expect:
  recovered: true
  steps: 0
