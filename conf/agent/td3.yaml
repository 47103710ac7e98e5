# SB3 TD3 with the paper's settings (docs/model.md §4): the only place these values live.
# Every key below `trained` is a stable_baselines3.TD3 constructor argument, except
# action_noise_std (σ of NormalActionNoise); target_policy_noise follows the fidelity.
_target_: sweep.engines.sb3.agents.make_td3
name: td3
label: td3
envs: [wagner, viscous]
trained: true
policy: MlpPolicy
policy_kwargs: {net_arch: [400, 300]}
learning_rate: 1.0e-3
buffer_size: 1000000
learning_starts: ${scale.learning_starts}
batch_size: 256
tau: 0.005
gamma: 0.98
train_freq: [1, episode]
gradient_steps: -1               # as many gradient steps as the episode had env steps
policy_delay: 2
target_policy_noise: ${fidelity.target_policy_noise}
target_noise_clip: 0.5
action_noise_std: 0.1
replay_buffer_kwargs: {handle_timeout_termination: true}
