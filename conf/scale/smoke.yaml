# For tests and the demo: the plumbing of every run at the smallest budget (its cost on your
# host: python -m analysis costs --runs runs).
# The numbers are per env: env.budget.smoke.
name: smoke
# TD3's actor and critics with 64-64 hidden layers instead of the agent's 400-300
# (conf/agent/td3.yaml; recorded in each run's config.yaml): a smoke run exercises the
# plumbing in seconds and its finished folder stays under 1 MB (a 400-300 model.zip, with
# targets and Adam moments, is 6 MB). quick and paper train the agent's own nets.
net_arch: [64, 64]
eval_every: ${env.budget.smoke.eval_every}
eval_episodes: ${env.budget.smoke.eval_episodes}
learning_starts: ${env.budget.smoke.learning_starts}
# the most episodes of each final evaluation (0: as the experiment lists them)
final_episodes: ${oc.select:env.budget.smoke.final_episodes,0}
