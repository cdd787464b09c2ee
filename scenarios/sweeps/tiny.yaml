description: >
  Tiny sweep for tests and CI: two directions, balancing only, very short runs.
base: paper_stance_base.yaml
duration: 0.6
directions: [0.0, 90.0]
push:
  body: pelvis
  start: 0.1
  duration: 0.1
impulse:
  upper: 40.0
  resolution: 20.0
variants:
  - {name: balance-closed-form, stepping: false, distribution: closed-form}
