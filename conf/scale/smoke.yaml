# Seconds per run: for tests and the demo.
name: smoke
eval_every: 400
eval_episodes: 10
learning_starts: 200
