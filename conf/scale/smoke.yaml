# Seconds to a couple of minutes per run: for tests and the demo.
# The numbers are per env: env.budget.smoke.
name: smoke
eval_every: ${env.budget.smoke.eval_every}
eval_episodes: ${env.budget.smoke.eval_episodes}
learning_starts: ${env.budget.smoke.learning_starts}
# the most episodes of each final evaluation (0: as the experiment lists them)
final_episodes: ${oc.select:env.budget.smoke.final_episodes,0}
