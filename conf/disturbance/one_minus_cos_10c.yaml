# The 1 − cos gust of one_minus_cos.yaml, 10 chords long (the transfer matrix's gusts).
defaults:
  - one_minus_cos
name: one_minus_cos_10c
eval: [one_minus_cos_10c]
length: 10.0
