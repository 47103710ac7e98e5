# A constant sensor offset per episode, b ~ N(0, (sigma·scale[j])²), drawn from the episode
# seed (sweep.envs.perturb.SensorBias; docs/perturbations.md).
sensor_bias:
  _target_: sweep.envs.perturb.SensorBias
  name: sensor_bias
  apply: both        # both | train | eval
  sigma: 0.05
  scale: {lift: 1.0, dp: 1.0}
