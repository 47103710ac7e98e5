# + the classical model's wake states α_eff, x̂₁, x̂₂ (unscaled); the viscous env has none.
_target_: sweep.envs.observations.FullWake
name: full_wake
envs: [wagner]
