description: >
  Unitree G1 (wbc/robots/g1, imported from its URDF with the arms held by position
  servos), double support, no push, 10 s. Gravity compensation and balance alone.
robot: g1
duration: 10.0
expect:
  recovered: true
  steps: 0
