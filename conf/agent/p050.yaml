# Proportional control with gain 0.5 (for sweeps over baselines).
defaults:
  - proportional
gain: 0.5
