# Random steps and impulses of ḣ (docs/model.md §2).
_target_: sweep.envs.disturbances.ImpulsiveDisturbance
name: impulsive
env: wagner
eval: [impulsive]
max_events: 20
max_hdot: 0.01
max_hddot: 0.007
