# The default training disturbance of env=wagner.
defaults:
  - smooth
