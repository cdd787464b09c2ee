description: >
  Balance-only push-recovery envelope in the paper's stance (envelope_paper_stance.yaml's
  protocol), with and without the torso strategy (controller.balance.torso_strategy,
  docs/equations.md): 16 directions, a 0.2 s push on the torso, impulse bisected to 2 N s
  in [0, 160] N s; judged by the `clean` criterion (docs/sweep.md has the `recovered` one
  beside it).
base: paper_stance_base.yaml
duration: 6.0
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
  upper: 160.0
  resolution: 2.0
  monotonicity_checks: 2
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
