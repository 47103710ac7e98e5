# An LQG designed from the model: delay-augmented plant with a disturbance state
# ḧ_{k+1} = disturbance_pole·ḧ_k + w, LQR on y_{k+1}² + r·a², steady Kalman filter.
_target_: sweep.controllers.lqg.lqg_designed
name: lqg_designed
label: lqg_designed
envs: [wagner]
r: 1.0e-3
disturbance_pole: 0.95
hddot_std: 0.01
meas_std: 1.0e-3
