description: >
  The paper's Fig. 6/7: the same stance, pushed from the front by 650 N for 0.2 s (130 N
  s). The paper reports two steps to stop; the QP here (this file's distribution and the
  default) takes three, at each of 0.95-1.05 x this push, cleanly at 0.95-1.04 x (at
  1.05 x a loaded foot slides 1.03 cm and an ankle passes its range by 1.3 deg;
  docs/equations.md, "Landing"). The closed form (--distribution closed-form)
  recovers it in several steps, a count that moves with the push's last percent and the
  CPU (4-7 over 0.98-1.02 x this force on an AMD EPYC, falling at 1.01 x), so it is no
  expected outcome.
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
  distribution: qp
  stepping:
    enabled: true
expect:
  recovered: true
  steps: 3
