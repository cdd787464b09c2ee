description: >
  Side push at the back of the upper body (the paper's Fig. 10): 100 N to the left for
  0.2 s (20 N s) on the torso, behind and above its joints. Recovered by balancing alone.
duration: 5.0
pushes:
  - body: torso
    point: [-0.10, 0.0, 0.15]   # the back of the torso, body frame [m]
    force: [0.0, 100.0, 0.0]    # world [N]
    start: 1.0
    duration: 0.2
expect:
  recovered: true
  steps: 0
