description: Double support, no push, 10 s. Gravity compensation and balance alone.
duration: 10.0
expect:
  recovered: true
  steps: 0
