# Proportional control with gain 0.25 (for sweeps over baselines).
defaults:
  - proportional
gain: 0.25
