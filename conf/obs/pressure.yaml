# + the pressure jump at chord positions `sensors` (x̂ ∈ (−½, ½)), each /`scale`.
# Defaults per env (conf/env/*.yaml): Wagner x̂ = 0, 0.25 (/0.01); viscous 7 sensors by
# fidelity (/0.1). Other sensors: obs.sensors=[-0.25,0,0.25,0.4]
_target_: sweep.envs.observations.Pressure
name: pressure
envs: [wagner, viscous]
sensors: ${env.pressure_sensors}
scale: ${env.pressure_scale}
