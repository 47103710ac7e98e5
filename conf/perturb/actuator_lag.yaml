# First-order actuator lag T·ẏ = u − y on the normalised action, exact for an input held over
# the agent step τ: y_k = e^{−τ/T} y_{k−1} + (1 − e^{−τ/T}) u_k (sweep.envs.perturb.ActuatorLag).
actuator_lag:
  _target_: sweep.envs.perturb.ActuatorLag
  name: actuator_lag
  apply: both        # both | train | eval
  time_constant: 0.3 # T, convective times (τ = 0.1 on the Wagner env)
