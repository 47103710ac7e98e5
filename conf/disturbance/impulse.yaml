# One deterministic ḧ impulse (the impulse-response figure).
_target_: sweep.envs.disturbances.ImpulseDisturbance
name: impulse
env: wagner
eval: [impulse]
index: 10
amplitude: 0.007
