description: >
  Push from the front on the abdomen, 50 N backward for 0.2 s (10 N s). Recovered by
  balancing alone.
duration: 5.0
pushes:
  - body: torso
    point: [0.12, 0.0, 0.10]    # the torso_push site: front of the abdomen
    force: [-50.0, 0.0, 0.0]
    start: 1.0
    duration: 0.2
expect:
  recovered: true
  steps: 0
