description: >
  The paper's stance (right foot 0.10 m ahead), 200 N backward on the torso for 0.2 s
  (40 N s, 0.43 m/s), QP distribution; just beyond what balancing alone stops (33.8 N s,
  docs/sweep.md).
  The capture point leaves the support late and sideways, behind the rear (left) heel
  towards the front foot's side. Keeping the front foot (the nearest sole) would not
  capture: the rear foot, kept 0.2 m on its own side, would land beside the capture
  point. The step gate keeps the rear foot because the front foot's step is the one that
  captures: one step.
duration: 4.0
stance:
  left_foot: [0.0, 0.09, 0.0]
  right_foot: [0.10, -0.09, 0.0]
  com_height: 0.85
pushes:
  - body: torso
    point: [0.0, 0.0, 0.10]
    force: [-200.0, 0.0, 0.0]
    start: 1.0
    duration: 0.2
controller:
  distribution: qp
  stepping:
    enabled: true
expect:
  recovered: true
  steps: 1
