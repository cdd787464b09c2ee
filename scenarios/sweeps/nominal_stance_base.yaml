description: >
  Base of the nominal-stance envelope: the robot's nominal stance (feet side by side, CoM
  over the sole centres at robot.yaml's height, 0.85 m for CB), no push (the sweep adds
  it), balancing with the default (realisable) CoP limit.
duration: 4.2
