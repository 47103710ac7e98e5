# The paper's budgets (SPEC §4): 1 000 000 steps (Wagner), 500 000 (viscous).
name: paper
eval_every: 10000
eval_episodes: 10
learning_starts: 10000
