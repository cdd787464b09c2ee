description: >
  The paper-stance envelope (envelope_paper_stance.yaml's protocol) on the default floor
  (MuJoCo's noslip passes, floor.noslip_iterations 10), on MuJoCo's own soft friction
  (floor.noslip_iterations 0, impratio 1) and on stiff friction without the noslip passes
  (floor.impratio 10; docs/plant.md, "Contact"), QP: balancing and stepping with the
  defaults. `criterion: clean` gives the clean table.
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
  - name: balance-qp-soft
    stepping: false
    distribution: qp
    overrides: {floor: {noslip_iterations: 0}}
  - name: balance-qp-stiff
    stepping: false
    distribution: qp
    overrides: {floor: {impratio: 10.0, noslip_iterations: 0}}
  - {name: stepping-qp, stepping: true, distribution: qp}
  - name: stepping-qp-soft
    stepping: true
    distribution: qp
    overrides: {floor: {noslip_iterations: 0}}
  - name: stepping-qp-stiff
    stepping: true
    distribution: qp
    overrides: {floor: {impratio: 10.0, noslip_iterations: 0}}
