"""Particle packing: move fluid particles to a discrete rest state of the SPH momentum equation
before a run, walls held where they are.

Why. Under a uniform pressure p and density rho, the WCSPH momentum equation of
:mod:`lagfsi.fluid.sph`, -sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2) grad_i W_ij, gives fluid particle i
the acceleration -(2p/rho) g_i with the kernel-gradient moment

    g_i = sum_j V_j grad_i W(x_i - x_j, h)        [1/m],

summed over fluid and wall neighbours, V_j the neighbour's volume (m_j/rho_j; a wall
particle's own cell). On a full lattice g = 0 by symmetry. Particles on concentric circles, or
cut by a curved wall, have |g| h ~ 0.05: with the real bulk modulus of water that residual
drives a slow flow whose density creep is as large as the whole signal of a vessel at 1 atm
(:mod:`lagfsi.validation.vessel`: the body-fitted vessel's pressure 22 % low without packing,
0.4 % off with it).

What. Shifting (Lind, Xu, Stansby & Rogers 2012, J. Comput. Phys. 231; used as a packing step
by Colagrossi et al. 2012 and, with a body-fitted boundary, by Zhu, Zhang & Hu 2021 in
SPHinXsys): x_i <- x_i - beta h^2 g_i, each shift capped at ``max_shift`` dx, the wall
particles held, the neighbour list rebuilt every iteration, until max_i |g_i| h <= tol.
The volumes are the caller's (they do not change); give the fluid equal volumes summing to
its region's area (or volume) so that the packed state is uniform in density.

The moment is a gather over CSR rows (each particle writes only its own slot), so the packed
positions are the same whatever the thread count. SI units.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba as nb
import numpy as np

from ..core import KERNELS, kernel_grad_factor, kernel_sigma, neighbor_csr, row_point
from ..errors import InputError, check_positive
from .options import DEFAULT_H_DX

Array = np.ndarray


@nb.njit(parallel=True, cache=True)
def gradient_moment_kernel(n_moving, x, vol, offsets, indices, kind, h, out):
    """g_i = sum_j V_j grad_i W_ij [1/m] for the first ``n_moving`` rows of x (N, dim) [m];
    vol (N,) [m^dim]; CSR neighbours (offsets (N+1,), indices); writes out (n_moving, dim)."""
    dim = x.shape[1]
    inv_h = 1.0 / h
    sigma = kernel_sigma(kind, h, dim)
    for i in nb.prange(n_moving):
        xi0, xi1, xi2 = row_point(x, i, dim)
        g0 = g1 = g2 = 0.0
        for k in range(offsets[i], offsets[i + 1]):
            j = indices[k]
            d0 = xi0 - x[j, 0]
            d1 = xi1 - x[j, 1]
            d2 = (xi2 - x[j, 2]) if dim == 3 else 0.0
            r2 = d0 * d0 + d1 * d1 + d2 * d2
            if r2 == 0.0:
                continue
            f = vol[j] * kernel_grad_factor(
                kind, math.sqrt(r2), inv_h, sigma
            )  # V_j grad W = V_j f x_ij
            g0 += f * d0
            g1 += f * d1
            g2 += f * d2
        out[i, 0] = g0
        out[i, 1] = g1
        if dim == 3:
            out[i, 2] = g2


def gradient_moment(
    x: Array, vol: Array, n_moving: int, h: float, kernel: str = "wendland_c2"
) -> Array:
    """The moment g (n_moving, dim) [1/m] of the first ``n_moving`` points of x (N, dim) [m]
    over all N points with volumes vol (N,) [m^dim] (module docstring)."""
    offsets, indices = neighbor_csr(x, 2.0 * h)
    out = np.zeros((n_moving, x.shape[1]))
    gradient_moment_kernel(n_moving, x, vol, offsets, indices, KERNELS[kernel], h, out)
    return out


@dataclass
class Packing:
    """Result of :func:`pack_fluid_points`: the packed points (n, dim) [m], the iterations used,
    the final max |g| h (dimensionless), the largest distance moved [m], and whether the
    tolerance was met."""

    points: Array
    iterations: int
    residual: float
    max_moved: float
    converged: bool


def _points(field: str, x, dim: int | None = None) -> Array:
    a = np.asarray(x, dtype=float)
    if a.ndim != 2 or a.shape[1] not in (2, 3) or (dim is not None and a.shape[1] != dim):
        want = f"(n, {dim})" if dim else "(n, 2) or (n, 3)"
        raise InputError(field, f"array of shape {a.shape}", f"an array of shape {want}")
    if not np.all(np.isfinite(a)):
        raise InputError(field, "non-finite coordinates", "finite positions in metres")
    return a


def _volumes(field: str, v, n: int) -> Array:
    a = np.asarray(v, dtype=float)
    if a.shape != (n,) or not np.all(np.isfinite(a)) or np.any(a <= 0.0):
        raise InputError(field, f"array of shape {a.shape}", f"{n} finite volumes > 0 [m^dim]")
    return a


def pack_fluid_points(
    points: Array,
    volume: Array,
    dx: float,
    wall_points: Array | None = None,
    wall_volume: Array | None = None,
    h_dx: float | None = None,
    kernel: str = "wendland_c2",
    tol: float = 2e-4,
    max_iter: int = 5000,
    beta: float = 0.4,
    max_shift: float = 0.1,
) -> Packing:
    """Shift fluid ``points`` (n, dim) [m] with volumes ``volume`` (n,) [m^dim] until
    max |g_i| h <= ``tol`` (module docstring), the ``wall_points`` (n_w, dim) with
    ``wall_volume`` (n_w,) held. ``dx`` [m] the spacing, h = ``h_dx`` dx and ``kernel`` those of
    the run's :class:`~lagfsi.fluid.FluidOptions` (``h_dx`` unset: its default for ``dim``). ``beta``: the shift per iteration over
    h^2 |g|; each shift at most ``max_shift`` dx. Returns a :class:`Packing` (not converged after
    ``max_iter`` iterations: the caller decides)."""
    x = _points("packing.points", points).copy()
    n, dim = x.shape
    vol = _volumes("packing.volume", volume, n)
    if wall_points is None:
        xw, vw = np.zeros((0, dim)), np.zeros(0)
    else:
        xw = _points("packing.wall_points", wall_points, dim)
        vw = _volumes("packing.wall_volume", wall_volume, xw.shape[0])
    dx = check_positive("packing.dx", dx)
    h = check_positive("packing.h_dx", DEFAULT_H_DX[dim] if h_dx is None else h_dx) * dx
    if kernel not in KERNELS:
        raise InputError("packing.kernel", kernel, f"one of {list(KERNELS)}")
    tol = check_positive("packing.tol", tol)
    beta = check_positive("packing.beta", beta)
    cap = check_positive("packing.max_shift", max_shift) * dx
    if beta > 0.5:  # the shift is an explicit diffusion step: larger ones oscillate
        raise InputError("packing.beta", beta, "a number in (0, 0.5]")
    if isinstance(max_iter, bool) or not isinstance(max_iter, int) or max_iter < 0:
        raise InputError("packing.max_iter", max_iter, "an integer >= 0")
    start = x.copy()
    allv = np.concatenate([vol, vw])
    it, residual = 0, math.inf
    while True:
        allx = np.vstack([x, xw])
        g = gradient_moment(allx, allv, n, h, kernel)
        residual = float(np.max(np.linalg.norm(g, axis=1)) * h) if n else 0.0
        if residual <= tol or it >= max_iter:
            break
        shift = -beta * h * h * g
        length = np.linalg.norm(shift, axis=1, keepdims=True)
        shift *= np.minimum(1.0, cap / np.maximum(length, 1e-300))
        x += shift
        it += 1
    moved = float(np.max(np.linalg.norm(x - start, axis=1))) if n else 0.0
    return Packing(x, it, residual, moved, residual <= tol)
