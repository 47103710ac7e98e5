# What a run costs on your host: python -m analysis costs --runs runs (README: Compute budget).
# The numbers are per env: env.budget.quick.
name: quick
eval_every: ${env.budget.quick.eval_every}
eval_episodes: ${env.budget.quick.eval_episodes}
learning_starts: ${env.budget.quick.learning_starts}
# the most episodes of each final evaluation (0: as the experiment lists them)
final_episodes: ${oc.select:env.budget.quick.final_episodes,0}
