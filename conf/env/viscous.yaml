# Viscous Re = 200 immersed-boundary env (SPEC §3); kwargs go to sweep.envs.ViscousEnv.
# Its defaults are the paper's best viscous cell: disturbance two_pulses (through
# disturbance/default_for_viscous.yaml) and memory 4; the command line overrides both.
name: viscous
kwargs: {}
obs_allowed: [no_wake, pressure]
default_memory: 4
# What each scale means for this env (the scale group picks one).
budget:
  smoke: {total_steps: 200, eval_every: 100, eval_episodes: 2, learning_starts: 100}
  quick: {total_steps: 20000, eval_every: 5000, eval_episodes: 10, learning_starts: 5000}
  paper: {total_steps: 500000, eval_every: 10000, eval_episodes: 10, learning_starts: 10000}
