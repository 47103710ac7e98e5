name: none
env: wagner
eval: [none]
