# The default training disturbance of env=viscous.
defaults:
  - two_pulses
