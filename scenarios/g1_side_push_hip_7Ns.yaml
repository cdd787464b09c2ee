description: >
  Unitree G1, side push at the pelvis: 36 N to the right for 0.2 s (7.2 N s, 0.22 m/s of
  CoM velocity on its 33.3 kg: side_push_hip_20Ns's on CB). Recovered by balancing alone.
robot: g1
duration: 5.0
pushes:
  - body: pelvis
    point: [0.0, 0.0, 0.0]
    force: [0.0, -36.0, 0.0]
    start: 1.0
    duration: 0.2
expect:
  recovered: true
  steps: 0
