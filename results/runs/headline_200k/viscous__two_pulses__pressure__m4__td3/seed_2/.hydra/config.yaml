env:
  name: viscous
  kwargs:
    terminate_on_lift: true
    n_steps: 100
    tau: 0.03
    alpha_ddot_max: 10.0
    lift_scale: 0.2
    lift_limit: 1.6
    alpha_limit: 1.0471975511965976
    alpha_dot_limit: 1.8
    action_variation_weight: 2.0
    violation_penalty: 100.0
    record_history: false
    record_vorticity: false
    vorticity_times:
    - 0.5
    - 1.0
    - 1.5
    - 2.0
    - 2.5
    - 3.0
    backend: torch
    device: cpu
    dtype: float32
    solver:
      re: 200.0
      dx: 0.015
      dt: 0.006
      xlim:
      - -1.25
      - 1.5
      ylim:
      - -0.5
      - 0.5
      n_plate: null
      ds_ratio: 1.4
      ddf: roma
      if_taps: 13
      dtype: float64
      steady_t_end: 5.0
      cfl_max: null
  budget:
    smoke:
      total_steps: 200
      eval_every: 100
      eval_episodes: 2
      learning_starts: 100
      final_episodes: 2
    quick:
      total_steps: 20000
      eval_every: 5000
      eval_episodes: 10
      learning_starts: 5000
    paper:
      total_steps: 500000
      eval_every: 10000
      eval_episodes: 10
      learning_starts: 10000
  default_memory: 4
  pressure_sensors: ${fidelity.viscous_sensors}
  pressure_scale: 0.1
  pulse_ranges:
    sigma:
    - 0.04
    - 0.1
    y0:
    - -0.25
    - 0.25
    amp_y_max: 3.0
    y_cutoff: 0.1
    first_t0: 0.5
    max_delay: 1.5
disturbance:
  _target_: sweep.envs.pulses.RandomPulses
  name: two_pulses
  env: viscous
  eval:
  - one_pulse
  - two_pulses
  - three_pulses
  n_pulses: 2
  forcing: ${forcing}
  ranges: ${env.pulse_ranges}
obs:
  _target_: sweep.envs.observations.Pressure
  name: pressure
  envs:
  - wagner
  - viscous
  sensors: ${env.pressure_sensors}
  scale: ${env.pressure_scale}
memory: 4
agent:
  _target_: sweep.engines.sb3.agents.make_td3
  name: td3
  label: td3
  envs:
  - wagner
  - viscous
  trained: true
  policy: MlpPolicy
  policy_kwargs:
    net_arch:
    - 400
    - 300
  learning_rate: 0.001
  buffer_size: 1000000
  learning_starts: ${scale.learning_starts}
  batch_size: 256
  tau: 0.005
  gamma: 0.98
  train_freq:
  - 1
  - episode
  gradient_steps: -1
  policy_delay: 2
  target_policy_noise: ${fidelity.target_policy_noise}
  target_noise_clip: 0.5
  action_noise_std: 0.1
  replay_buffer_kwargs:
    handle_timeout_termination: true
scale:
  name: quick
  eval_every: ${env.budget.quick.eval_every}
  eval_episodes: ${env.budget.quick.eval_episodes}
  learning_starts: ${env.budget.quick.learning_starts}
  final_episodes: ${oc.select:env.budget.quick.final_episodes,0}
  net_arch: null
fidelity:
  name: paper
  target_policy_noise: 0.1
  smooth_amplitude: 'n'
  wake_input: zoh
  pressure_factor: paper
  wake_c: exact
  viscous_sensors:
  - -0.2
  - -0.133333333333
  - -0.066666666667
  - 0.0
  - 0.066666666667
  - 0.133333333333
  - 0.2
forcing:
  name: authors_code
  x0: -1.0
  sigma_t: 0.02
  amp_x_max: 2.0
  normalisation: authors_code
engine:
  _target_: sweep.engines.sb3.train.Runner
  name: sb3
  device: cpu
  precision: fp32
  max_population: 1
  threads: 0
seed: 2
name: headline_200k
grid: null
runs_dir: runs
total_steps: 200000
torch_threads: 1
keep_every: 100000
keep_replay_buffer: true
lock_wait: 0.0
progress: auto
logger: none
final_evals:
- disturbance: one_pulse
  episodes: 10
  series: 0
  terminate_on_lift: false
  vorticity: false
  perturb: null
- disturbance: two_pulses
  episodes: 10
  series: 0
  terminate_on_lift: false
  vorticity: false
  perturb: null
- disturbance: three_pulses
  episodes: 10
  series: 0
  terminate_on_lift: false
  vorticity: false
  perturb: null
- disturbance: representative
  episodes: 1
  series: 1
  terminate_on_lift: false
  vorticity: true
  perturb: null
- disturbance: extreme
  episodes: 1
  series: 1
  terminate_on_lift: false
  vorticity: true
  perturb: null
perturb: {}
eval_seed_base: 1000000
final_seed_base: 2000000
eval_disturbances: {}
