description: >
  Side push large enough to need a step with either distribution: 350 N to the left for
  0.2 s (70 N s, 0.75 m/s of CoM velocity) on the torso at the height of the abdomen. The capture point leaves the
  support polygon beyond the left foot's outer edge: the left (near) foot steps out
  sideways, so the legs never cross (see docs/equations.md, "Stepping"). The summary's
  leg_collisions counts ticks with a MuJoCo contact between the two legs.
duration: 5.0
pushes:
  - body: torso
    point: [0.0, 0.0, 0.10]
    force: [0.0, 350.0, 0.0]
    start: 1.0
    duration: 0.2
controller:
  stepping:
    enabled: true
expect:
  recovered: true
  steps: 1
