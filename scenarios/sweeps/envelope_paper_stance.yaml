description: >
  Push-recovery envelope in the paper's stance: 16 horizontal directions, a 0.2 s push on
  the torso (abdomen height), impulse bisected to 2 N s in [0, 160] N s; balancing only
  and with stepping, each with the closed-form and the QP distribution.
base: paper_stance_base.yaml
duration: 6.0   # stepping needs the time to settle (docs/sweep.md: 3.5 s cut it short)
directions: 16
push:
  body: torso
  point: [0.0, 0.0, 0.1]
  start: 1.0
  vary: force
  duration: 0.2
impulse:
  lower: 0.0
  upper: 160.0
  resolution: 2.0
  monotonicity_checks: 2   # two runs below each result: evidence if recovery is not monotone
variants:
  - {name: balance-closed-form, stepping: false, distribution: closed-form}
  - {name: balance-qp, stepping: false, distribution: qp}
  - {name: stepping-closed-form, stepping: true, distribution: closed-form}
  - {name: stepping-qp, stepping: true, distribution: qp}
