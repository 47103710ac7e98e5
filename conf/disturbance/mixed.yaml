# Smooth or impulsive with probability 1/2 per episode; evaluated on both. The two parts'
# parameters are those of smooth.yaml and impulsive.yaml.
_target_: sweep.envs.disturbances.MixedDisturbance
name: mixed
env: wagner
eval: [smooth, impulsive]
smooth: {scale: 0.01, modes: [5, 50], amplitude: "${fidelity.smooth_amplitude}"}
impulsive: {max_events: 20, max_hdot: 0.01, max_hddot: 0.007}
