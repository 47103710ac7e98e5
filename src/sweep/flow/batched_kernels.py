"""Planned operators of the plate problem on torch tensors, for B flows at once.

Each operator is the batched twin of a numpy one and applies it to fields of shape
(B, nx, ny) (indexed [b, i, j]) with the same formulas, so that member b of a batched call
equals the numpy operator on field b to round-off:

- ``LGFConvolutionT``: ψ = −Δx²(G ∗ ω) by the zero-padded FFT convolution of ``poisson``
  (real FFT along x̂, complex along ŷ, the kernel transform of the cached operators);
- ``HeatT``: E(h/2) = exp(½νh L_h) as two zero-padded 13-tap correlations
  (``integrating_factor``);
- ``advection_t``: N(ω) = −∇·(ω û) with û = (u_ψ + cos α − α̇ŷ, v_ψ + sin α + α̇x̂)
  (``advection``, its numpy path) and the per-member CFL number max(|û_x| + |û_y|)/Δx;
- ``PulseSourceT``: the curl of the pulsed point forces of ``forcing`` at the interior
  nodes, for the (member, pulse) pairs active at the stage time (|t − t₀| ≤ 4σ_t).

Two implementations of the FFT and the correlation: ``"torch"`` (torch.fft and conv2d, any
device) and ``"scipy"`` (scipy.fft and scipy.ndimage on the CPU tensors' memory, without a
copy; faster than torch's CPU kernels on this grid). The default is ``"scipy"`` on the CPU
and ``"torch"`` elsewhere. Per-member coefficients (cos α, α̇, …) are float64 tensors cast
to the field dtype where they meet a field.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch
import torch.nn.functional as F

from . import jit
from .forcing import SKIP_SIGMAS, PulseParams
from .grid import Grid
from .poisson import LGFConvolution

KERNELS = ("torch", "scipy")


def default_kernels(device: torch.device) -> str:
    return "scipy" if device.type == "cpu" else "torch"


class LGFConvolutionT:
    """ψ on the box from a source on the whole box, for a batch (the full-window plan of
    ``poisson.LGFConvolution``)."""

    def __init__(self, conv: LGFConvolution, dtype: torch.dtype, device, kernels: str):
        self.nx, self.ny = conv.grid.shape
        self.px, self.py = conv.px, conv.py
        cdt = torch.complex64 if dtype == torch.float32 else torch.complex128
        self.khat = torch.as_tensor(conv.khat, device=device).to(cdt)
        self.khat_np = conv.khat.astype(np.complex64 if dtype == torch.float32 else np.complex128)
        self.kernels = kernels

    def __call__(self, source: torch.Tensor) -> torch.Tensor:
        nx, ny, px, py = self.nx, self.ny, self.px, self.py
        if self.kernels == "scipy":
            import scipy.fft as sfft  # noqa: PLC0415

            a = sfft.rfft(source.numpy(), n=px, axis=-2)
            b = sfft.fft(a, n=py, axis=-1, overwrite_x=True)
            b *= self.khat_np
            c = sfft.ifft(b, axis=-1, overwrite_x=True)[..., :ny]
            return torch.from_numpy(np.ascontiguousarray(sfft.irfft(c, n=px, axis=-2)[..., :nx, :]))
        a = torch.fft.rfft(source, n=px, dim=-2)
        b = torch.fft.fft(a, n=py, dim=-1)
        b *= self.khat
        c = torch.fft.ifft(b, dim=-1)[..., :ny]
        return torch.fft.irfft(c, n=px, dim=-2)[..., :nx, :].contiguous()


class HeatT:
    """E(τ)ω = (e ⋆_x̂)(e ⋆_ŷ)ω, zero outside the box, for a batch (``IntegratingFactor``)."""

    def __init__(self, taps: np.ndarray, dtype: torch.dtype, device, kernels: str):
        self.taps_np = np.asarray(taps, dtype=np.float32 if dtype == torch.float32 else np.float64)
        t = torch.as_tensor(self.taps_np, device=device)
        self.half = t.numel() // 2
        self.wx = t.reshape(1, 1, -1, 1)
        self.wy = t.reshape(1, 1, 1, -1)
        self.kernels = kernels

    def __call__(self, omega: torch.Tensor) -> torch.Tensor:
        if self.kernels == "scipy":
            from scipy.ndimage import correlate1d  # noqa: PLC0415

            a = correlate1d(omega.numpy(), self.taps_np, axis=-2, mode="constant", cval=0.0)
            return torch.from_numpy(correlate1d(a, self.taps_np, axis=-1, mode="constant"))
        x = F.conv2d(omega.unsqueeze(1), self.wx, padding=(self.half, 0))
        return F.conv2d(x, self.wy, padding=(0, self.half)).squeeze(1)


class AdvectionT:
    """N(ω, ψ; α, α̇) and the CFL number per member (``advection.Advection``): torch ops
    (its numpy path) or, with ``kernels="scipy"`` and numba installed, its fused numba loop
    ``jit.advect`` member by member on the CPU tensors' memory."""

    def __init__(self, grid: Grid, dtype: torch.dtype, device, kernels: str = "torch"):
        self.inv2dx = 0.5 / grid.dx
        self.invdx = 1.0 / grid.dx
        self.y_mid = torch.as_tensor(grid.y[1:-1], device=device).reshape(1, 1, -1)
        self.x_mid = torch.as_tensor(grid.x[1:-1], device=device).reshape(1, -1, 1)
        self.dtype = dtype
        self.use_jit = kernels == "scipy" and jit.HAVE_NUMBA
        if self.use_jit:
            jit.warm_up()
            npdt = np.float32 if dtype == torch.float32 else np.float64
            self.xs, self.ys = grid.x.astype(npdt), grid.y.astype(npdt)
            self.ux = np.zeros((grid.nx - 1, grid.ny), npdt)
            self.vy = np.zeros((grid.nx, grid.ny - 1), npdt)

    def _jit(self, omega, psi, alpha, alpha_dot, want_cfl):
        w, p = omega.numpy(), psi.numpy()
        out = np.empty_like(w)
        a = alpha.numpy()
        ca, sa, ad = np.cos(a), np.sin(a), alpha_dot.numpy()
        cfl = np.zeros(w.shape[0])
        for b in range(w.shape[0]):
            cfl[b] = jit.advect(
                w[b], p[b], ca[b], sa[b], ad[b], self.xs, self.ys, self.inv2dx, self.invdx,
                self.ux, self.vy, out[b], want_cfl,
            )  # fmt: skip
        return torch.from_numpy(out), (torch.from_numpy(cfl) if want_cfl else None)

    def __call__(
        self,
        omega: torch.Tensor,
        psi: torch.Tensor,
        alpha: torch.Tensor,
        alpha_dot: torch.Tensor,
        want_cfl: bool = False,
    ) -> tuple[torch.Tensor, torch.Tensor | None]:
        """(N with a zero outer ring, max(|û_x| + |û_y|)/Δx per member if asked, else None)."""
        if self.use_jit:
            return self._jit(omega, psi, alpha, alpha_dot, want_cfl)
        dt = self.dtype
        a = alpha.reshape(-1, 1, 1)
        ad = alpha_dot.reshape(-1, 1, 1)
        uc = (psi[:, :, 2:] - psi[:, :, :-2]) * self.inv2dx
        vc = (psi[:, :-2, :] - psi[:, 2:, :]) * self.inv2dx
        fx = (uc[:, :-1] + uc[:, 1:]) * 0.5 + (torch.cos(a) - ad * self.y_mid).to(dt)
        fy = (vc[:, :, :-1] + vc[:, :, 1:]) * 0.5 + (torch.sin(a) + ad * self.x_mid).to(dt)
        cfl = None
        if want_cfl:
            c = fx[:, :-1].abs() + fx[:, 1:].abs() + fy[..., :-1].abs() + fy[..., 1:].abs()
            cfl = 0.5 * torch.amax(c, dim=(1, 2)).to(torch.float64) * self.invdx
        fx = fx * ((omega[:, :-1, 1:-1] + omega[:, 1:, 1:-1]) * 0.5)
        fy = fy * ((omega[:, 1:-1, :-1] + omega[:, 1:-1, 1:]) * 0.5)
        out = torch.zeros_like(omega)
        out[:, 1:-1, 1:-1] = (fx[:, :-1] - fx[:, 1:] + fy[..., :-1] - fy[..., 1:]) * self.invdx
        return out, cfl


class BatchPulses:
    """The force pulses of each member (host arrays, one row per pulse, ``member`` its
    owner); ``live(t, c_h)`` picks the pairs active at each member's stage time."""

    FIELDS = ("x0", "y0", "sigma_x", "sigma_y", "t0", "sigma_t", "amp_x", "amp_y")

    def __init__(self, pulses: Sequence[Sequence[PulseParams]]):
        self.pulses = [tuple(p) for p in pulses]
        rows = [(b, p) for b, ps in enumerate(self.pulses) for p in ps]
        self.member = np.array([b for b, _ in rows], dtype=np.int64)
        self.values = np.array(
            [[getattr(p, f) for f in self.FIELDS] for _, p in rows], dtype=np.float64
        ).reshape(-1, len(self.FIELDS))
        self.paper = np.array([p.normalisation == "paper_text" for _, p in rows], dtype=bool)

    def __len__(self) -> int:
        return len(self.pulses)

    def live(self, stage_t: np.ndarray) -> np.ndarray:
        """Row indices of the pulses active at their member's time ``stage_t[member]``."""
        if self.member.size == 0:
            return self.member
        t = stage_t[self.member]
        return np.flatnonzero(np.abs(t - self.values[:, 4]) <= SKIP_SIGMAS * self.values[:, 5])


class PulseSourceT:
    """curl f at the interior nodes of the members with active pulses (``PulseForcing``)."""

    def __init__(self, grid: Grid, dtype: torch.dtype, device):
        xu, yu = grid.u_edge_coordinates()
        xv, yv = grid.v_edge_coordinates()
        # interior edges (both end nodes off the outer ring), as in forcing.PulseForcing
        as_t = lambda a: torch.as_tensor(a, device=device)[None]  # noqa: E731
        self.xu, self.yu = as_t(xu[1:-1, 1:-1]), as_t(yu[1:-1, 1:-1])
        self.xv, self.yv = as_t(xv[1:-1, 1:-1]), as_t(yv[1:-1, 1:-1])
        self.nx, self.ny, self.dx = grid.nx, grid.ny, grid.dx
        self.device, self.dtype = device, dtype

    def add(
        self, out: torch.Tensor, pulses: BatchPulses, stage_t: np.ndarray, alpha: torch.Tensor
    ) -> None:
        """out[b] += curl f_b(t_b) for every member b with an active pulse (in place)."""
        rows = pulses.live(stage_t)
        if rows.size == 0:
            return
        dev = self.device
        member = torch.as_tensor(pulses.member[rows], device=dev)
        v = torch.as_tensor(pulses.values[rows], device=dev)
        t = torch.as_tensor(stage_t[pulses.member[rows]], device=dev)
        paper = torch.as_tensor(pulses.paper[rows], device=dev)
        x0, y0, sx, sy, t0, st, ax, ay = (v[:, k].reshape(-1, 1, 1) for k in range(8))
        a = alpha[member].reshape(-1, 1, 1)
        ca, sa = torch.cos(a), torch.sin(a)
        tt = ((t.reshape(-1, 1, 1) - t0) / st) ** 2
        p = paper.reshape(-1, 1, 1)
        c = torch.where(
            p,
            torch.exp(-tt) / (np.pi**1.5 * sx * sy * st),
            torch.exp(-tt) / (2.0 * np.pi * sx * sy),
        )
        k = torch.where(p, 1.0, 0.5)

        def profile(x, y):
            xw, yw = x * ca + y * sa, -x * sa + y * ca
            gx, gy = (xw - x0) / sx, (yw - y0) / sy
            return c * torch.exp(-k * (gx * gx + gy * gy))

        n = rows.size
        fu = torch.zeros((n, self.nx, self.ny - 1), dtype=torch.float64, device=dev)
        fv = torch.zeros((n, self.nx - 1, self.ny), dtype=torch.float64, device=dev)
        fu[:, 1:-1, 1:-1] = (ax * ca - ay * sa) * profile(self.xu, self.yu)
        fv[:, 1:-1, 1:-1] = (ax * sa + ay * ca) * profile(self.xv, self.yv)
        fu, fv = fu.to(self.dtype), fv.to(self.dtype)
        src = (fv[:, 1:, 1:-1] - fv[:, :-1, 1:-1]) / self.dx - (
            fu[:, 1:-1, 1:] - fu[:, 1:-1, :-1]
        ) / self.dx
        inner = out[:, 1:-1, 1:-1]
        inner.index_add_(0, member, src)
