description: >
  The paper's Fig. 4/5: double support with the right foot forward; a 550 N backward
  push on the abdomen at t = 2 s for 0.2 s (110 N s). The paper reports a trigger at
  2.15 s, one step, and balancing again from 2.75 s. The QP (this file's distribution,
  the default) takes two: the first, 0.68 m back, is as long as the swing hip's 45 deg
  extension stop lets it be and leaves the capture point at the new heel (docs/equations.md,
  "Landing"); two at 0.95, 0.96, 0.98 x and at each of 0.99-1.05 x this push
  (tests/test_scenarios.py checks 0.99-1.01), three at 0.97 x. The closed form
  (--distribution closed-form) needs several, a count that can move with the push's last
  percent and the CPU (3 over 0.98-1.02 x this force on an AMD EPYC).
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
  distribution: qp
  stepping:
    enabled: true
expect:
  recovered: true
  steps: 2
