# The paper's budgets (docs/model.md §4): 1 000 000 steps (Wagner), 500 000 (viscous).
# The numbers are per env: env.budget.paper.
name: paper
eval_every: ${env.budget.paper.eval_every}
eval_episodes: ${env.budget.paper.eval_episodes}
learning_starts: ${env.budget.paper.learning_starts}
# the most episodes of each final evaluation (0: as the experiment lists them)
final_episodes: ${oc.select:env.budget.paper.final_episodes,0}
