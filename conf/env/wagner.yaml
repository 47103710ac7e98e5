# Classical Wagner/Jones state-space env (SPEC §2); kwargs go to sweep.envs.WagnerEnv.
name: wagner
kwargs: {}
steps: {smoke: 800, quick: 50000, paper: 1000000}
obs_allowed: [no_wake, pressure, full_wake]
default_memory: 1
