# The classical Wagner/Jones state-space env (docs/model.md §2): sweep.envs.WagnerEnv.
# kwargs holds every constant of the POMDP (sweep.envs.wagner.WagnerEnvParams); the
# disturbance and the observation set are objects of their own groups.
name: wagner
default_memory: 1
# what an observation set's `sensors`/`scale` default to on this env (conf/obs/pressure.yaml)
pressure_sensors: [0.0, 0.25]   # two sensors determine both pressure parts (paper §3)
pressure_scale: 0.01
kwargs:
  fidelity: ${fidelity.name}
  terminate_on_lift: true       # training and checkpoint evaluations; final evaluations set it
  n_steps: 200                  # episode length (t ≤ 20)
  tau: 0.1                      # agent step (convective times)
  alpha_ddot_max: 0.1           # α̈ = a·α̈_max
  lift_scale: 0.02              # s_L: lift observation c_L/s_L, reward 1 − |c_L|/s_L, limit s_L
  pivot: 0.0                    # d, pivot behind the midchord
  wake_input: ${fidelity.wake_input}
  pressure_factor: ${fidelity.pressure_factor}
  wake_c: ${fidelity.wake_c}
# What each scale means for this env (the scale group picks one).
budget:
  # smoke: final evaluations capped at 100 episodes (batched: about a second)
  smoke: {total_steps: 800, eval_every: 400, eval_episodes: 10, learning_starts: 200, final_episodes: 100}
  quick: {total_steps: 50000, eval_every: 5000, eval_episodes: 10, learning_starts: 10000}
  paper: {total_steps: 1000000, eval_every: 10000, eval_episodes: 10, learning_starts: 10000}
