# Viscous Re = 200 immersed-boundary env (SPEC §3); kwargs go to sweep.envs.ViscousEnv.
# Its defaults are the paper's best viscous cell: disturbance two_pulses (through
# disturbance/default_for_viscous.yaml) and memory 4; the command line overrides both.
name: viscous
# Constructor kwargs (sweep.envs.viscous.ViscousEnvParams); the code's defaults are the
# paper's: lift scale 0.2 and limit 1.6 on c_L, 7 pressure sensors (by fidelity), solver
# {} = SolverParams(). forcing: authors_code (x0 = -1, sigma_t = 0.02, A_x ~ U[0, 2]: the
# values that reproduce the Table; default in both fidelities) | paper_text (the text's
# eq. forcing, x0 = -0.5, sigma_t = 0.2, D_x ~ U[0, 3]). Override: env.kwargs.forcing=paper_text
# or '+env.kwargs.solver={dx:0.0075,dt:0.003,if_taps:15}' (the Δx/2 grid).
kwargs:
  forcing: authors_code
obs_allowed: [no_wake, pressure]
default_memory: 4
# What each scale means for this env (the scale group picks one).
budget:
  smoke: {total_steps: 200, eval_every: 100, eval_episodes: 2, learning_starts: 100}
  quick: {total_steps: 20000, eval_every: 5000, eval_episodes: 10, learning_starts: 5000}
  paper: {total_steps: 500000, eval_every: 10000, eval_episodes: 10, learning_starts: 10000}
