# Actuator resolution: a_k = step·round(u_k/step) (sweep.envs.perturb.ActionQuantisation).
action_quantisation:
  _target_: sweep.envs.perturb.ActionQuantisation
  name: action_quantisation
  apply: both        # both | train | eval
  step: 0.1
