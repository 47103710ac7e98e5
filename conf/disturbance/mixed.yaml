# Smooth or impulsive with probability 1/2 per episode; evaluated on both.
name: mixed
env: wagner
eval: [smooth, impulsive]
