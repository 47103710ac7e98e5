# Rate limit |a_k − a_{k−1}| ≤ max_change on the normalised action, a_{−1} = 0
# (sweep.envs.perturb.ActionRateLimit).
action_rate_limit:
  _target_: sweep.envs.perturb.ActionRateLimit
  name: action_rate_limit
  apply: both        # both | train | eval
  max_change: 0.2
