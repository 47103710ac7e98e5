"""Free-space Poisson solve ψ = −Δx² (G ∗ ω) by FFT convolution with the LGF.

On the unbounded lattice the streamfunction of a vorticity field supported in the node box
solves L_h ψ = −ω exactly, with L_h the 5-point Laplacian of spacing Δx and G the LGF of
``lgf.py`` (units: ω in 1/time, ψ in length²/time). The convolution is linear (not
periodic): the source window and the output box are zero-padded to FFT sizes
P ≥ n_out + n_src − 1 per axis (``scipy.fft.next_fast_len``), so nothing aliases. The
kernel is transformed once, when the operator is planned.

A source *window* may be smaller than the output box: the correction fields of the
constraint solve live in a few cells around the plate, and convolving only that window is
about 4× cheaper than a full-box solve.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.fft as sfft

from .grid import Grid


@dataclass(frozen=True)
class Window:
    """Index window [i_lo, i_lo + ni) × [j_lo, j_lo + nj) of the node box."""

    i_lo: int
    j_lo: int
    ni: int
    nj: int

    @property
    def slices(self) -> tuple[slice, slice]:
        return (slice(self.i_lo, self.i_lo + self.ni), slice(self.j_lo, self.j_lo + self.nj))

    @classmethod
    def full(cls, grid: Grid) -> Window:
        return cls(0, 0, grid.nx, grid.ny)

    @classmethod
    def bounding(cls, mask: np.ndarray) -> Window:
        """Smallest window containing every True entry of ``mask`` (shape of the box)."""
        ii = np.where(mask.any(axis=1))[0]
        jj = np.where(mask.any(axis=0))[0]
        return cls(int(ii[0]), int(jj[0]), int(ii[-1] - ii[0] + 1), int(jj[-1] - jj[0] + 1))


class LGFConvolution:
    """Planned operator ω|window ↦ ψ on the whole node box, ψ = −Δx² Σ_s G(· − s) ω_s.

    ``table`` is G(m, n) for 0 ≤ m < nx, 0 ≤ n < ny (``lgf.lgf_table(nx − 1, ny − 1)``).
    The transform order (real FFT along x first, then complex along y, and the reverse
    with cropping) skips the zero padding where it can.
    """

    def __init__(
        self,
        grid: Grid,
        table: np.ndarray | None,
        window: Window,
        dtype=np.float64,
        khat: np.ndarray | None = None,
    ):
        self.grid = grid
        self.window = window
        self.dtype = np.dtype(dtype)
        nx, ny = grid.shape
        self.px = sfft.next_fast_len(nx + window.ni - 1, real=True)
        self.py = sfft.next_fast_len(ny + window.nj - 1, real=False)
        if khat is None:
            if table is None or table.shape[0] < nx or table.shape[1] < ny:
                raise ValueError(f"an LGF table of at least {nx}×{ny} entries is needed")
            khat = self.kernel_transform(table)
        if khat.shape != (self.px // 2 + 1, self.py):
            raise ValueError(f"kernel transform of shape {khat.shape} does not fit this plan")
        self.khat = khat.astype(np.complex64 if self.dtype == np.float32 else np.complex128)

    def kernel_transform(self, table: np.ndarray) -> np.ndarray:
        """FFT of the padded kernel k[m mod P] = −Δx² G(m − i_lo), m ∈ [−(ni − 1), nx − 1]."""
        nx, ny = self.grid.shape
        w = self.window
        mx = np.arange(-(w.ni - 1), nx)
        my = np.arange(-(w.nj - 1), ny)
        kernel = np.zeros((self.px, self.py))
        kernel[np.ix_(mx % self.px, my % self.py)] = (
            -(self.grid.dx**2) * table[np.ix_(np.abs(mx - w.i_lo), np.abs(my - w.j_lo))]
        )
        return sfft.fft(sfft.rfft(kernel, axis=0), axis=1)

    def __call__(self, source: np.ndarray) -> np.ndarray:
        """ψ on the box (shape (nx, ny)) from the source restricted to the window.

        ``source`` may be the whole-box field (the window is cut out) or the window itself.
        """
        if source.shape != (self.window.ni, self.window.nj):
            source = source[self.window.slices]
        nx, ny = self.grid.shape
        a = sfft.rfft(source, n=self.px, axis=0)
        b = sfft.fft(a, n=self.py, axis=1, overwrite_x=True)
        b *= self.khat
        c = sfft.ifft(b, axis=1, overwrite_x=True)[:, :ny]
        return sfft.irfft(c, n=self.px, axis=0)[:nx]
