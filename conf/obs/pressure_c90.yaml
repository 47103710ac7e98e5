# One pressure sensor at 90 % chord (x̂ = 0.4), scaled as obs=pressure:
# a layout of the sensor-placement study (experiment=wagner_sensors, docs/studies.md).
defaults:
  - pressure
name: pressure_c90
envs: [wagner]
sensors: [0.4]
