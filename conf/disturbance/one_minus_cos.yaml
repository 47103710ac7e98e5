# The discrete "1 − cos" gust of aircraft-loads practice, met in plunge (ḣ = −w):
# w(t) = (amplitude/2)(1 − cos 2π(t − start)/length) for start ≤ t ≤ start + length.
# Lengths in chords (twice the gust gradient H), amplitude in U. Deterministic.
_target_: sweep.envs.disturbances.OneMinusCosGust
name: one_minus_cos
env: wagner
eval: [one_minus_cos]
amplitude: 0.01
length: 5.0
start: 2.0
