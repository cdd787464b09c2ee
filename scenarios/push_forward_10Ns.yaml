description: >
  Push from behind on the torso, 50 N forward for 0.2 s (10 N s). Recovered by balancing
  alone.
duration: 5.0
pushes:
  - body: torso
    point: [-0.10, 0.0, 0.10]
    force: [50.0, 0.0, 0.0]
    start: 1.0
    duration: 0.2
expect:
  recovered: true
  steps: 0
