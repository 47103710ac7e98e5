name: smooth
env: wagner
eval: [smooth]
