description: >
  Base of the Unitree G1 envelope: its nominal stance (robot.yaml: soles side by side,
  CoM over their centres at 0.682 m), no push (the sweep adds it), balancing with the
  default (realisable) CoP limit.
robot: g1
duration: 6.0
