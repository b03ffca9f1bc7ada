contact:
  stiffness: 2e6
  dissipation: 1.5
sim: &s
  step: 0.0005
limits: {}
