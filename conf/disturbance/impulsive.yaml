name: impulsive
env: wagner
eval: [impulsive]
