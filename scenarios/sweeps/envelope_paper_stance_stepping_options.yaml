description: >
  Stepping push-recovery envelope in the paper's stance (envelope_paper_stance.yaml's
  protocol), QP, with the stepping options of docs/equations.md: the centroidal moment's
  scope ('free', 'stepping' the default, 'always'), the swing leg inside its joint ranges
  (on by default with the wider scopes), the landing ramp, the height curve ending on the
  floor. 16 directions, a 0.2 s push on the torso,
  impulse bisected to 2 N s in [0, 160] N s; `criterion: clean` gives the clean table.
base: paper_stance_base.yaml
duration: 6.0
directions: 16
criterion: recovered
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
  - name: free
    stepping: true
    distribution: qp
    overrides:
      controller:
        balance: {centroidal_scope: free}
        stepping: {swing_ranges: false}
  - name: scope-stepping
    stepping: true
    distribution: qp
    overrides:
      controller:
        balance: {centroidal_scope: stepping}
        stepping: {swing_ranges: false}
  - {name: stepping-qp, stepping: true, distribution: qp}
  - name: always
    stepping: true
    distribution: qp
    overrides:
      controller:
        balance: {centroidal_scope: always}
        stepping: {swing_ranges: false}
  - name: always-ranges
    stepping: true
    distribution: qp
    overrides: {controller: {balance: {centroidal_scope: always}}}
  - name: always-ranges-ramp
    stepping: true
    distribution: qp
    overrides:
      controller:
        balance: {centroidal_scope: always}
        stepping: {landing_time: 0.05}
  - name: all-four
    stepping: true
    distribution: qp
    overrides:
      controller:
        balance: {centroidal_scope: always}
        stepping: {landing_time: 0.05, landing_depth: 0.0, descent_speed: 0.3}
