name: impulse
env: wagner
eval: [impulse]
