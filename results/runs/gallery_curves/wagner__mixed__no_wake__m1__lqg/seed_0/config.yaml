cell:
  name: gallery_curves
  env: wagner
  disturbance: mixed
  obs: no_wake
  memory: 1
  agent: lqg
  gain: null
  fidelity: paper
  scale: paper
  seed: 0
  total_steps: 0
  eval_disturbances:
  - smooth
  - impulsive
env:
  name: wagner
  kwargs:
    fidelity: paper
    terminate_on_lift: true
    n_steps: 200
    tau: 0.1
    alpha_ddot_max: 0.1
    lift_scale: 0.02
    pivot: 0.0
    wake_input: zoh
    pressure_factor: paper
    wake_c: exact
  budget:
    smoke:
      total_steps: 800
      eval_every: 400
      eval_episodes: 10
      learning_starts: 200
      final_episodes: 100
    quick:
      total_steps: 50000
      eval_every: 5000
      eval_episodes: 10
      learning_starts: 10000
    paper:
      total_steps: 1000000
      eval_every: 10000
      eval_episodes: 10
      learning_starts: 10000
  default_memory: 1
  pressure_sensors:
  - 0.0
  - 0.25
  pressure_scale: 0.01
  pulse_ranges: {}
disturbance:
  _target_: sweep.envs.disturbances.MixedDisturbance
  name: mixed
  env: wagner
  eval:
  - smooth
  - impulsive
  smooth:
    scale: 0.01
    modes:
    - 5
    - 50
    amplitude: 'n'
  impulsive:
    max_events: 20
    max_hdot: 0.01
    max_hddot: 0.007
obs:
  _target_: sweep.envs.observations.ObservationSet
  name: no_wake
  envs:
  - wagner
  - viscous
memory: 1
agent:
  _target_: sweep.controllers.lqg.paper_lqg
  name: lqg
  label: lqg
  envs:
  - wagner
scale:
  name: paper
  eval_every: 10000
  eval_episodes: 10
  learning_starts: 10000
  final_episodes: 0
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
  name: sb3
  device: cpu
  precision: fp32
  max_population: 1
  threads: 0
seed: 0
name: gallery_curves
runs_dir: runs/gallery_curves
total_steps: 1000000
torch_threads: 1
keep_every: 100000
keep_replay_buffer: false
lock_wait: 0.0
progress: log
logger: none
final_evals:
- disturbance: smooth
  episodes: 1000
  series: 3
  terminate_on_lift: false
  vorticity: false
  perturb: null
- disturbance: impulsive
  episodes: 1000
  series: 3
  terminate_on_lift: false
  vorticity: false
  perturb: null
perturb: {}
eval_seed_base: 1000000
final_seed_base: 2000000
eval_disturbances:
  impulsive:
    _target_: sweep.envs.disturbances.ImpulsiveDisturbance
    name: impulsive
    env: wagner
    eval:
    - impulsive
    max_events: 20
    max_hdot: 0.01
    max_hddot: 0.007
  smooth:
    _target_: sweep.envs.disturbances.SmoothDisturbance
    name: smooth
    env: wagner
    eval:
    - smooth
    scale: 0.01
    modes:
    - 5
    - 50
    amplitude: 'n'
