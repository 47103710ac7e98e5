# SB3 SAC with the paper's networks and replay settings of TD3 (docs/model.md §4.1, docs/agents.md):
# every key below `algorithm` is a stable_baselines3.SAC constructor argument.
# `algorithm` names the SB3 class that loads this agent's saved models (sweep.ledger.final).
_target_: sweep.engines.sb3.agents.make_sac
name: sac
label: sac
envs: [wagner, viscous]
trained: true
algorithm: SAC
policy: MlpPolicy
policy_kwargs: {net_arch: [400, 300]}   # actor and both critics, as TD3's
learning_rate: 1.0e-3
buffer_size: 1000000
learning_starts: ${scale.learning_starts}
batch_size: 256
tau: 0.005
gamma: 0.98
train_freq: [1, episode]
gradient_steps: -1               # as many gradient steps as the episode had env steps
ent_coef: auto                   # α learnt, starting at 1 (SB3's "auto")
target_entropy: auto             # −dim(action) = −1
target_update_interval: 1
use_sde: false
replay_buffer_kwargs: {handle_timeout_termination: true}
