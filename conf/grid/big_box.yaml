# @package _global_
# The paper's Δx = 0.015, Δt = 0.006 on a larger box [-2, 2.5] × [-1, 1] (3.3× the cells):
# tests the box boundaries (vorticity leaving the box is lost; the pulses sit at x₀ = -1,
# 0.25 inside the paper box's inflow edge).
env:
  kwargs:
    solver: {dx: 0.015, dt: 0.006, if_taps: 13, xlim: [-2.0, 2.5], ylim: [-1.0, 1.0]}
