# The viscous transfer matrix (docs/studies.md): every finished viscous policy below source=
# on one, two and three pulses and on the Table's representative and extreme episodes, and
# the baselines (no control, proportional control), at the same episode seeds:
#   python -m sweep.evaluate transfer experiment=viscous_transfer source=runs/viscous_curves
name: viscous_transfer
env: viscous
episodes: 10
series: 0
seed_base: 2000000
disturbances:
  - one_pulse
  - two_pulses
  - three_pulses
  - {disturbance: representative, episodes: 1}
  - {disturbance: extreme, episodes: 1}
baselines: [none, p025, p050, p075, p100]
