# The Wagner transfer matrix (docs/studies.md): every finished Wagner policy below source=
# evaluated on each disturbance here, and the baselines, at the same episode seeds; no
# training. The results are a ledger of their own in <runs_dir>/<name>/:
#   python -m sweep.evaluate transfer experiment=wagner_transfer source=runs/wagner_boxplots
name: wagner_transfer
env: wagner
episodes: 100        # per disturbance unless an entry says otherwise
series: 0            # time series recorded per table (the first episodes)
seed_base: 2000000   # = final_seed_base: the smooth and impulsive columns repeat the runs' finals
disturbances:
  - smooth
  - impulsive
  - mixed
  # the 1 − cos gust (deterministic: one episode each) at 2, 5 and 10 chords
  - {disturbance: one_minus_cos_2c, episodes: 1}
  - {disturbance: one_minus_cos, episodes: 1}
  - {disturbance: one_minus_cos_10c, episodes: 1}
baselines: [none, lqg]
