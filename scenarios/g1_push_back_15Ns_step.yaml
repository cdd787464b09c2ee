description: >
  Unitree G1, push from the front on the torso, 75 N backward for 0.2 s (15 N s, 0.45 m/s
  of CoM velocity: 1.4 x what balancing alone stops, 10.8 N s), 0.1 m above the torso
  link's origin. Either distribution recovers with one backward step (from 13.5 to 16.5 N
  s too); not cleanly: the landing foot peaks at 2.3-3.2 x the weight and slides 1.0-1.4 cm
  (docs/robots.md, "Shipped robots").
robot: g1
duration: 5.0
pushes:
  - body: torso_link
    point: [0.0, 0.0, 0.10]
    force: [-75.0, 0.0, 0.0]
    start: 1.0
    duration: 0.2
controller:
  stepping:
    enabled: true
expect:
  recovered: true
  steps: 1
