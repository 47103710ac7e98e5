# One pressure sensor at 50 % chord (x̂ = 0), scaled as obs=pressure:
# a layout of the sensor-placement study (experiment=wagner_sensors, docs/studies.md).
defaults:
  - pressure
name: pressure_c50
envs: [wagner]
sensors: [0.0]
