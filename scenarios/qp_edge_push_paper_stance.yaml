description: >
  The paper's stance (right foot forward) and a backward push on the abdomen, 150 N for
  0.2 s (30 N s), that drives the desired CoP to the back edge of the support polygon.
  Balancing only, with the paper's literal CoP limit (the supporting convex hull): the
  closed form (eq. 14) then commands pulling normal forces on the front foot; the QP keeps
  every normal force >= 0. Run `wbc compare` on it.
duration: 4.0
stance:
  left_foot: [0.0, 0.09, 0.0]
  right_foot: [0.10, -0.09, 0.0]
  com_height: 0.85
pushes:
  - body: torso
    point: [0.12, 0.0, 0.10]
    force: [-150.0, 0.0, 0.0]
    start: 1.0
    duration: 0.2
controller:
  balance:
    cop_limit: support-polygon
  stepping:
    enabled: false
expect:
  recovered: true
  steps: 0
