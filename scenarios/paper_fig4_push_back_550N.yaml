description: >
  The paper's Fig. 4/5: double support with the right foot forward; a 550 N backward push
  on the abdomen at t = 2 s for 0.2 s (110 N s). The paper reports a trigger at 2.15 s, one
  step, and balancing again from 2.75 s.
duration: 6.0
stance:
  left_foot: [0.0, 0.09, 0.0]
  right_foot: [0.10, -0.09, 0.0]   # right foot forward
  com_height: 0.85
pushes:
  - body: torso
    point: [0.12, 0.0, 0.10]       # front of the abdomen (site torso_push)
    force: [-550.0, 0.0, 0.0]
    start: 2.0
    duration: 0.2
controller:
  stepping:
    enabled: true
expect:
  recovered: true
  steps: 5
