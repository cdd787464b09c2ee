description: >
  Stepping push-recovery envelope in the paper's stance (envelope_paper_stance.yaml's
  protocol), QP: the defaults, and each of the capture-point law's landing defaults taken
  back in turn (docs/equations.md, "Landing"): the touchdown at the planned time (back to
  the height curve 0.02 m below the floor, a 1 m/s press and a 0.3 s swing), the landing
  ramp, the torso's yaw moment (the pelvis yaw hold then acts), and the centroidal moment's
  scope 'free' with the swing unbounded. 16 directions, a 0.2 s push on the torso,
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
  - {name: stepping-qp, stepping: true, distribution: qp}
  - name: early-touchdown
    stepping: true
    distribution: qp
    overrides:
      controller: {stepping: {landing_depth: 0.02, descent_speed: 1.0, swing_time: 0.3}}
  - name: no-ramp
    stepping: true
    distribution: qp
    overrides: {controller: {stepping: {landing_time: 0.0}}}
  - name: no-yaw-moment
    stepping: true
    distribution: qp
    overrides: {controller: {stepping: {yaw_momentum_time: 0.0}}}
  - name: free
    stepping: true
    distribution: qp
    overrides:
      controller:
        balance: {centroidal_scope: free}
        stepping: {swing_ranges: false}
