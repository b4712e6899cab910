"""Linear stability of the particle lattice under pressure: why the default h / dx is what it is.

Under a uniform pressure p and density rho the WCSPH momentum equation (:mod:`lagfsi.fluid.sph`)
moves particle i with a_i = -(2 p / rho^2) sum_j m_j grad_i W_ij: down the gradient of the
potential (p / rho^2) sum_i m_i sum_j m_j W_ij. Walls and fluid start on the square (cubic)
lattice of spacing dx, where that gradient vanishes by symmetry; but the lattice is a minimum of
the potential only for some h. Displacing the particles by u_j = u exp(i k . x_j), the linearised
equation on the lattice is (continuity density, constant p/rho^2 apart from the EOS)

    omega^2 u = (2 p / rho) dx^dim H(k) u + rho c0^2 dx^(2 dim) s(k) s(k)^T u,

    H(k) = sum_r hess W(r) (1 - cos k.r),    s(k) = sum_r grad W(r) sin k.r,

sums over the lattice vectors r != 0 within the support. The second term is the sound: it
stiffens the mode along s(k). A mode across it (or any mode where s(k) = 0, e.g. at the edge of
the Brillouin zone) feels H(k) alone, and where H(k) has a negative eigenvalue it grows at

    sigma = sqrt(2 (p / rho) |lambda|) / dx,    lambda = dx^(dim + 2) min_k min_{e . s = 0} e.H(k).e,

whatever c0 is: a shear-like rearrangement of the lattice that releases the potential's energy
into the flow. Measured in a periodic box at p = 1000 Pa, dx = 1 cm (tests/fluid/test_lattice.py),
it grows where lambda < 0 and decays where lambda = 0, at the rate above; in a still tank it
starts at the side walls and runs along the floor, where the pressure is highest.

For Wendland C2 lambda < 0 at h = 1.5 dx in 2-D and 3-D; it is 0 (stable) for h in
[1.98, 2.01] dx in 2-D and [1.39, 1.46] dx in 3-D (:func:`stable_h_windows`), hence
``FluidOptions``' defaults (2.0 and 1.45). Particle shifting descends the same potential
(:mod:`lagfsi.fluid.shifting`), so it does not cure an unstable lattice: it drives it.
Dehnen & Aly (2012, MNRAS 425:1068) use a dispersion relation of this kind for the pairing
instability of SPH lattices.

Units: lambda is dimensionless (the lattice in units of dx); sigma in 1/s.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from ..core import KERNELS, kernel_grad_factor, kernel_sigma
from ..errors import InputError

Array = np.ndarray

#: Relative step of the central difference of (dW/dr)/r in the Hessian.
_FD = 1e-6


def _lattice_vectors(h_dx: float, dim: int) -> Array:
    """The lattice vectors r != 0 of the unit lattice within the support 2 h_dx, (n, dim)."""
    reach = int(math.ceil(2.0 * h_dx))
    pts = np.array(list(itertools.product(range(-reach, reach + 1), repeat=dim)), float)
    r = np.linalg.norm(pts, axis=1)
    return pts[(r > 0) & (r < 2.0 * h_dx)]


def _pair_terms(kernel: str, h_dx: float, dim: int) -> tuple[Array, Array, Array]:
    """Lattice vectors (n, dim), the grad W factors f = (dW/dr)/r (n,), and the Hessians
    hess W(r) = f I + (df/dr / r) r r^T (n, dim, dim), on the unit lattice (dx = 1)."""
    kind = KERNELS[kernel]
    inv_h = 1.0 / h_dx
    sigma = kernel_sigma(kind, h_dx, dim)
    vec = _lattice_vectors(h_dx, dim)
    r = np.linalg.norm(vec, axis=1)
    f = np.array([kernel_grad_factor(kind, x, inv_h, sigma) for x in r])
    eps = _FD * h_dx
    df = np.array([kernel_grad_factor(kind, x + eps, inv_h, sigma)
                   - kernel_grad_factor(kind, x - eps, inv_h, sigma) for x in r]) / (2 * eps)  # fmt: skip
    hess = f[:, None, None] * np.eye(dim)[None] + (df / r)[:, None, None] * (
        vec[:, :, None] * vec[:, None, :]
    )
    return vec, f, hess


def lattice_lambda(
    kernel: str, h_dx: float, dim: int, n_k: int | None = None, box: int | None = None
) -> tuple[float, Array]:
    """The least transverse stiffness lambda of the square (dim 2) or cubic (dim 3) lattice under
    pressure, and the wave vector k (dim,) [1/dx] where it occurs (module docstring): lambda < 0
    is unstable. ``n_k`` wave vectors per axis over [0, pi] (default 64 in 2-D, 16 in 3-D; the
    lattice's symmetry covers the rest of the zone); or, with ``box``, those a periodic box of
    ``box`` particles per side holds, k = 2 pi m / box."""
    if kernel not in KERNELS:
        raise InputError("kernel", kernel, f"one of {list(KERNELS)}")
    if dim not in (2, 3):
        raise InputError("dim", dim, "2 or 3")
    if not (isinstance(h_dx, (int, float)) and 0.5 < h_dx <= 4.0):
        raise InputError("h_dx", h_dx, "a number in (0.5, 4]")
    n_k = n_k or (64 if dim == 2 else 16)
    vec, f, hess = _pair_terms(kernel, float(h_dx), dim)
    best, where = math.inf, np.zeros(dim)
    axis = (np.linspace(0.0, math.pi, n_k) if box is None
            else 2.0 * math.pi * np.arange(box // 2 + 1) / box)  # fmt: skip
    for k in itertools.product(axis, repeat=dim):
        k = np.array(k)
        phase = vec @ k
        H = np.einsum("n,nab->ab", 1.0 - np.cos(phase), hess)
        s = (np.sin(phase) * f) @ vec
        norm = np.linalg.norm(s)
        if norm > 1e-12 * max(1.0, np.abs(f).max()):
            # the modes across s: an orthonormal basis of s's complement
            basis = np.linalg.svd(np.eye(dim) - np.outer(s, s) / norm**2)[0][:, : dim - 1]
            lam = float(np.linalg.eigvalsh(basis.T @ H @ basis)[0])
        else:
            lam = float(np.linalg.eigvalsh(H)[0])
        if lam < best:
            best, where = lam, k
    return best, where


def growth_rate(
    kernel: str, h_dx: float, dim: int, p_over_rho: float, dx: float, box: int | None = None
) -> float:
    """The lattice's growth rate sigma [1/s] under a pressure p with p / rho = ``p_over_rho``
    [m^2/s^2] at spacing ``dx`` [m]: sqrt(2 (p / rho) max(-lambda, 0)) / dx (module
    docstring); 0 where the lattice is stable. ``box``: as in :func:`lattice_lambda`."""
    lam, _ = lattice_lambda(kernel, h_dx, dim, box=box)
    if lam >= 0.0 or p_over_rho <= 0.0:
        return 0.0
    return math.sqrt(2.0 * p_over_rho * -lam) / dx


def stable_h_windows(kernel: str, dim: int, lo: float = 1.2, hi: float = 2.5,
                     step: float = 0.01) -> list[tuple[float, float]]:  # fmt: skip
    """The ranges [a, b] of h / dx on a grid of ``step`` in [lo, hi] where the lattice is stable
    (lambda >= -1e-12), e.g. [(1.98, 2.01)] and more for Wendland C2 in 2-D."""
    grid = np.round(np.arange(lo, hi + 0.5 * step, step), 10)
    stable = [lattice_lambda(kernel, float(h), dim)[0] >= -1e-12 for h in grid]
    out, start = [], None
    for k, ok in enumerate(stable):
        if ok and start is None:
            start = k
        if start is not None and (not ok or k == len(stable) - 1):
            end = k if ok else k - 1
            out.append((float(grid[start]), float(grid[end])))
            start = None
    return out
