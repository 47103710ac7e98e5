# Pulse forcing of the viscous env as the authors' code applies it (docs/model.md §3, §7):
# f = (A_x, A_y)/(2π σ_x σ_y) exp(−½[(x−x₀)²/σ_x² + (y−y₀)²/σ_y²]) exp(−(t−t₀)²/σ_t²).
# These values reproduce the paper's Table: the default in both fidelities.
name: authors_code
x0: -1.0
sigma_t: 0.02
amp_x_max: 2.0
normalisation: authors_code
