# The paper's LQG K(z) (docs/model.md §2), in normalised units with negative feedback.
_target_: sweep.controllers.lqg.paper_lqg
name: lqg
label: lqg
envs: [wagner]
