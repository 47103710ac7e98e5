# Fourier sine series of ḧ, modes 5…50, rescaled to max |ḧ| = scale (docs/model.md §2).
_target_: sweep.envs.disturbances.SmoothDisturbance
name: smooth
env: wagner
eval: [smooth]
scale: 0.01
modes: [5, 50]
amplitude: ${fidelity.smooth_amplitude}
