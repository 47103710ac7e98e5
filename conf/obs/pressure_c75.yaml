# One pressure sensor at 75 % chord (x̂ = 0.25), scaled as obs=pressure:
# a layout of the sensor-placement study (experiment=wagner_sensors, docs/studies.md).
defaults:
  - pressure
name: pressure_c75
envs: [wagner]
sensors: [0.25]
