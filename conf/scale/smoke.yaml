# Seconds to a couple of minutes per run: for tests and the demo.
# The numbers are per env: env.budget.smoke.
name: smoke
eval_every: ${env.budget.smoke.eval_every}
eval_episodes: ${env.budget.smoke.eval_episodes}
learning_starts: ${env.budget.smoke.learning_starts}
