description: >
  Base of the envelope sweeps: the paper's stance (right foot 0.10 m forward, CoM at
  0.85 m), no push (the sweep adds it), balancing with the default (realisable) CoP limit.
duration: 3.5
stance:
  left_foot: [0.0, 0.09, 0.0]
  right_foot: [0.10, -0.09, 0.0]
  com_height: 0.85
