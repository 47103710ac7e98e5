# Classical Wagner/Jones state-space env (SPEC §2); kwargs go to sweep.envs.WagnerEnv.
name: wagner
kwargs: {}
obs_allowed: [no_wake, pressure, full_wake]
default_memory: 1
# What each scale means for this env (the scale group picks one).
budget:
  smoke: {total_steps: 800, eval_every: 400, eval_episodes: 10, learning_starts: 200}
  quick: {total_steps: 50000, eval_every: 5000, eval_episodes: 10, learning_starts: 10000}
  paper: {total_steps: 1000000, eval_every: 10000, eval_episodes: 10, learning_starts: 10000}
