description: >
  Unitree G1, push from the front on the torso, 18 N backward for 0.2 s (3.6 N s, 0.11 m/s
  of CoM velocity: push_backward_10Ns's on CB), 0.1 m above the torso link's origin.
  Recovered by balancing alone.
robot: g1
duration: 5.0
pushes:
  - body: torso_link
    point: [0.0, 0.0, 0.10]
    force: [-18.0, 0.0, 0.0]
    start: 1.0
    duration: 0.2
expect:
  recovered: true
  steps: 0
