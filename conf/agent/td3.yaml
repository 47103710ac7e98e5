# SB3 TD3 exactly as SPEC §4; target_policy_noise follows the fidelity group.
name: td3
label: td3
td3:
  policy: MlpPolicy
  net_arch: [400, 300]
  learning_rate: 1.0e-3
  buffer_size: 1000000
  learning_starts: ${scale.learning_starts}
  batch_size: 256
  tau: 0.005
  gamma: 0.98
  train_freq: [1, episode]
  gradient_steps: -1
  policy_delay: 2
  target_policy_noise: ${fidelity.target_policy_noise}
  target_noise_clip: 0.5
  action_noise_std: 0.1
