# Proportional control with gain 0.75 (for sweeps over baselines).
defaults:
  - proportional
gain: 0.75
