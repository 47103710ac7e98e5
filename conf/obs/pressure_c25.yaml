# One pressure sensor at 25 % chord (x̂ = -0.25), scaled as obs=pressure:
# a layout of the sensor-placement study (experiment=wagner_sensors, docs/studies.md).
defaults:
  - pressure
name: pressure_c25
envs: [wagner]
sensors: [-0.25]
