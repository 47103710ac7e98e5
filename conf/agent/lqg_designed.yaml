# An LQG designed from the model (env=wagner); see sweep.controllers.lqg.
name: lqg_designed
label: lqg_designed
