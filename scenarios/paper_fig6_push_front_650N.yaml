description: >
  The paper's Fig. 6/7: the same stance, pushed from the front by 650 N for 0.2 s
  (130 N s). The paper reports two steps to stop.
duration: 6.0
stance:
  left_foot: [0.0, 0.09, 0.0]
  right_foot: [0.10, -0.09, 0.0]
  com_height: 0.85
pushes:
  - body: torso
    point: [0.12, 0.0, 0.10]
    force: [-650.0, 0.0, 0.0]
    start: 2.0
    duration: 0.2
controller:
  stepping:
    enabled: true
expect:
  recovered: true
  steps: 9
