# The viscous Re = 200 immersed-boundary env (docs/model.md §3): sweep.envs.ViscousEnv.
# kwargs holds every constant of the POMDP (sweep.envs.viscous.ViscousEnvParams) and of
# the flow solver (sweep.flow.SolverParams). Its defaults are the paper's best viscous
# cell: disturbance two_pulses (through disturbance/default_for_viscous.yaml) and memory 4.
# The Δx/2 grid: env.kwargs.solver.dx=0.0075 env.kwargs.solver.dt=0.003 env.kwargs.solver.if_taps=15
name: viscous
default_memory: 4
pressure_sensors: ${fidelity.viscous_sensors}
pressure_scale: 0.1             # s_L/2: Δp is a force per length, like F_y = c_L/2
# the distributions of the random pulses (conf/disturbance/*_pulse*.yaml)
pulse_ranges:
  sigma: [0.04, 0.1]            # σ_x, σ_y ~ U[0.04, 0.1]
  y0: [-0.25, 0.25]             # y₀ ~ U[−0.25, 0.25]
  amp_y_max: 3.0                # A_y between −3(y₀ − 0.1)/0.35 and −3(y₀ + 0.1)/0.35
  y_cutoff: 0.1
  first_t0: 0.5                 # t₀ of the first pulse
  max_delay: 1.5                # each next pulse delayed by U[0, 1.5]
kwargs:
  terminate_on_lift: true       # the lift limit applies in training and checkpoint evaluations
  n_steps: 100                  # episode length (t ≤ 3)
  tau: 0.03                     # agent step = 5 solver steps
  alpha_ddot_max: 10.0
  lift_scale: 0.2               # s_L on c_L (the paper's 0.1 on f_y = c_L/2)
  lift_limit: 1.6               # on c_L (the paper's 0.8 on f_y)
  alpha_limit: 1.0471975511965976  # 60° in radians
  alpha_dot_limit: 1.8
  action_variation_weight: 2.0  # reward: −2|α̈_k − α̈_{k−1}|/α̈_max
  violation_penalty: 100.0
  record_history: false
  record_vorticity: false
  vorticity_times: [0.5, 1.0, 1.5, 2.0, 2.5, 3.0]
  backend: numpy                # batched evaluations: numpy (one flow at a time) | torch
  device: cpu                   # torch backend: cpu | cuda | cuda:1 …
  dtype: float64                # torch backend: float64 | float32 (c_L within 1e-4)
  solver:                       # sweep.flow.SolverParams
    re: 200.0
    dx: 0.015                   # 3/Re
    dt: 0.006                   # 0.4Δx
    xlim: [-1.25, 1.5]          # body-frame box (free space beyond it)
    ylim: [-0.5, 0.5]
    n_plate: null               # null: round(1/(ds_ratio·Δx)) = 48
    ds_ratio: 1.4
    ddf: roma
    if_taps: 13
    dtype: float64
    steady_t_end: 5.0           # impulsive start that defines the cached steady state
    cfl_max: null               # null: the scheme's limit (2.07 on this grid)
budget:
  # smoke: 2 episodes per checkpoint and at most 2 per final evaluation (seconds per episode)
  smoke: {total_steps: 200, eval_every: 100, eval_episodes: 2, learning_starts: 100, final_episodes: 2}
  quick: {total_steps: 20000, eval_every: 5000, eval_episodes: 10, learning_starts: 5000}
  paper: {total_steps: 500000, eval_every: 10000, eval_episodes: 10, learning_starts: 10000}
