# Viscous Re = 200 immersed-boundary env (SPEC §3); kwargs go to sweep.envs.ViscousEnv.
# Its defaults are the paper's best viscous cell: disturbance two_pulses (through
# disturbance/default_for_viscous.yaml) and memory 4; the command line overrides both.
name: viscous
kwargs: {}
steps: {smoke: 300, quick: 20000, paper: 500000}
obs_allowed: [no_wake, pressure]
default_memory: 4
