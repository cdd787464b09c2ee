description: >
  What the posture objective and the centroidal moment give, in the paper-stance envelope
  (envelope_paper_stance.yaml's protocol): each distribution with the defaults and with
  controller.posture off, and the QP with controller.balance.centroidal_moment off.
  `criterion: clean` gives the clean table.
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
  - name: balance-closed-form-no-posture
    stepping: false
    distribution: closed-form
    overrides: {controller: {posture: {enabled: false}}}
  - {name: balance-qp, stepping: false, distribution: qp}
  - name: balance-qp-no-posture
    stepping: false
    distribution: qp
    overrides: {controller: {posture: {enabled: false}}}
  - name: balance-qp-no-moment
    stepping: false
    distribution: qp
    overrides: {controller: {balance: {centroidal_moment: false}}}
  - {name: stepping-closed-form, stepping: true, distribution: closed-form}
  - name: stepping-closed-form-no-posture
    stepping: true
    distribution: closed-form
    overrides: {controller: {posture: {enabled: false}}}
  - {name: stepping-qp, stepping: true, distribution: qp}
  - name: stepping-qp-no-posture
    stepping: true
    distribution: qp
    overrides: {controller: {posture: {enabled: false}}}
  - name: stepping-qp-no-moment
    stepping: true
    distribution: qp
    overrides: {controller: {balance: {centroidal_moment: false}}}
