description: >
  Balance-only push-recovery envelope in the robot's nominal stance: 16 horizontal
  directions, a 0.2 s push on the torso 0.1 m above its origin from t = 1.0 s, 4.2 s runs,
  impulse bisected to 0.5 N s in [0, 120] N s; the closed form and the QP. Judged by the
  `clean` criterion: recovered with joints in range, torques within limits, no loaded foot
  sliding, posture restored (docs/outputs.md). The angular-momentum strategy's protocol
  (docs/sweep.md).
base: nominal_stance_base.yaml
directions: 16
criterion: clean
push:
  body: torso
  point: [0.0, 0.0, 0.1]
  start: 1.0
  vary: force
  duration: 0.2
impulse:
  lower: 0.0
  upper: 120.0
  resolution: 0.5
variants:
  - {name: balance-closed-form, stepping: false, distribution: closed-form}
  - {name: balance-qp, stepping: false, distribution: qp}
  # The torso strategy (tasks/torso_strategy.py; docs/equations.md, "Torso strategy").
  - name: balance-qp-torso
    stepping: false
    distribution: qp
    overrides:
      controller:
        balance: {torso_strategy: true}
