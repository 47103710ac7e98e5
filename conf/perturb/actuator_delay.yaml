# Extra actuator delay of whole agent steps: the env applies a_k = u_{k−steps}, zero before
# (sweep.envs.perturb.ActuatorDelay).
actuator_delay:
  _target_: sweep.envs.perturb.ActuatorDelay
  name: actuator_delay
  apply: both        # both | train | eval
  steps: 1
