# Explicit pulses: disturbance.pulses=[{y0:-0.1,sigma_x:0.05,sigma_y:0.05,t0:0.5,amp_x:1,amp_y:1}]
# (x0 and sigma_t default to the forcing's).
_target_: sweep.envs.pulses.custom_pulses
name: custom
env: viscous
eval: [custom]
pulses: []
forcing: ${forcing}
