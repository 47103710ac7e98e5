# Proportional control with gain 1.0 (for sweeps over baselines).
defaults:
  - proportional
gain: 1.0
