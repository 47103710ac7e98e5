# Gaussian sensor noise, fresh every agent step, seeded from the episode seed
# (sweep.envs.perturb.SensorNoise; docs/perturbations.md). std of channel j = sigma·scale[j];
# lift (c_L/s_L) and pressure (Δp/obs.scale) are normalised observations, so sigma is a
# fraction of s_L; add e.g. scale.alpha=0.01 to perturb α too.
# +perturb=[sensor_noise] perturb.sensor_noise.sigma=0.05 [perturb.sensor_noise.apply=eval]
sensor_noise:
  _target_: sweep.envs.perturb.SensorNoise
  name: sensor_noise
  apply: both        # both | train | eval
  sigma: 0.05
  scale: {lift: 1.0, dp: 1.0}
