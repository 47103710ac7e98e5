# The 1 − cos gust of one_minus_cos.yaml, 2 chords long (the transfer matrix's gusts).
defaults:
  - one_minus_cos
name: one_minus_cos_2c
eval: [one_minus_cos_2c]
length: 2.0
