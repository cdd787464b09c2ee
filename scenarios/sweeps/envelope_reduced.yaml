description: >
  Reduced envelope (docs/sweep.md): 8 directions, resolution 5 N s in [0, 80] N s,
  balancing only, closed form and QP, in the paper's stance.
base: paper_stance_base.yaml
duration: 3.0
directions: 8
push:
  body: torso
  point: [0.0, 0.0, 0.1]
  start: 1.0
  duration: 0.2
impulse:
  upper: 80.0
  resolution: 5.0
variants:
  - {name: balance-closed-form, stepping: false, distribution: closed-form}
  - {name: balance-qp, stepping: false, distribution: qp}
