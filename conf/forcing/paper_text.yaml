# Pulse forcing as the paper's text writes it (eq. forcing; docs/model.md §3, §7):
# f = (D_x, D_y)/(π^{3/2} σ_x σ_y σ_t) exp(−(x−x₀)²/σ_x² − (y−y₀)²/σ_y² − (t−t₀)²/σ_t²).
# Its impulse is 28–42× larger; on the paper's grid it diverges at t ≈ 0.51.
name: paper_text
x0: -0.5
sigma_t: 0.2
amp_x_max: 3.0
normalisation: paper_text
