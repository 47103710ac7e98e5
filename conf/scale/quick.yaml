# A laptop-hour for a ten-seed Wagner cell on two cores.
name: quick
eval_every: 5000
eval_episodes: 10
learning_starts: 10000
