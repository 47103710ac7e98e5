# Two pressure sensors at 25 %, 75 % chord (x̂ = -0.25, 0.25), scaled as obs=pressure:
# a layout of the sensor-placement study (experiment=wagner_sensors, docs/studies.md).
defaults:
  - pressure
name: pressure_c25_c75
envs: [wagner]
sensors: [-0.25, 0.25]
