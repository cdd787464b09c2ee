description: >
  Push-recovery envelope of the Unitree G1 (wbc/robots/g1) in its nominal stance: 8
  horizontal directions, a 0.2 s push on the torso link 0.1 m above its origin from
  t = 1.0 s, 6 s runs, impulse bisected to 0.25 N s in [0, 40] N s (G1 weighs 33.3 kg, CB
  93: 0.25 N s moves its CoM as CB's 0.7 N s); balancing alone with either distribution,
  and stepping with the QP. Judged by the `clean` criterion (docs/outputs.md).
base: g1_nominal_stance_base.yaml
directions: 8
criterion: clean
push:
  body: torso_link
  point: [0.0, 0.0, 0.1]
  start: 1.0
  vary: force
  duration: 0.2
impulse:
  lower: 0.0
  upper: 40.0
  resolution: 0.25
  monotonicity_checks: 2   # two runs below each result: stepping backwards is chaotic
variants:
  - {name: balance-closed-form, stepping: false, distribution: closed-form}
  - {name: balance-qp, stepping: false, distribution: qp}
  - {name: stepping-qp, stepping: true, distribution: qp}
