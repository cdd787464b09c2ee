description: >
  The paper-stance envelope (envelope_paper_stance.yaml's protocol) on MuJoCo's default soft
  friction (impratio 1), on stiff friction (floor.impratio 10) and with MuJoCo's noslip
  solver (floor.noslip_iterations 10; docs/plant.md, "Contact"), QP: balancing and stepping
  with the defaults. `criterion: clean` gives the clean table.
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
  - {name: balance-qp, stepping: false, distribution: qp}
  - name: balance-qp-stiff
    stepping: false
    distribution: qp
    overrides: {floor: {impratio: 10.0}}
  - {name: stepping-qp, stepping: true, distribution: qp}
  - name: stepping-qp-stiff
    stepping: true
    distribution: qp
    overrides: {floor: {impratio: 10.0}}
  - name: balance-qp-noslip
    stepping: false
    distribution: qp
    overrides: {floor: {noslip_iterations: 10}}
  - name: stepping-qp-noslip
    stepping: true
    distribution: qp
    overrides: {floor: {noslip_iterations: 10}}
