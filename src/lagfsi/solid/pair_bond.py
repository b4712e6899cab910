"""The paper-literal *pair-bond* solid: one central spring per bond (seed §2).

f_i = sum_j V_i V_j c w_ij s_ij x_ij/|x_ij|, stretch s_ij = |x_ij|/|X_ij| - 1. Central forces
obey the Cauchy relation lambda = G, so nu is pinned (1/4 in 3-D and plane strain, 1/3 in plane
stress; docs/validation.md §1) whatever c; c is calibrated so the model's E matches the material's.

All kernels gather: particle i writes only row i. Units: X, u [m], V [m^3 or m^2 t],
forces [N], stresses [Pa].
"""

from __future__ import annotations

import numba as nb
import numpy as np

from ..core import CUBIC_SPLINE, kernel_w, kernel_w_many


@nb.njit(cache=True, inline="always")
def _stretch(X, u, i, j, R, r):
    """Bond stretch s = r/R - 1 as (r^2 - R^2)/(R (r + R)), free of cancellation."""
    xu = 0.0
    uu = 0.0
    for a in range(X.shape[1]):
        du = u[j, a] - u[i, a]
        xu += (X[j, a] - X[i, a]) * du
        uu += du * du
    return (2.0 * xu + uu) / (R * (r + R))


@nb.njit(cache=True, inline="always")
def _spring_over_r(X, u, i, j, c, beta, face2, h, dim):
    """k_ij w(R) s_ij / r for bond i-j: times V_i V_j x_ij it is the bond's force on i [N];
    k_ij = (c_i + c_j)/2, times ``beta`` for face bonds (R^2 < face2)."""
    R2 = 0.0
    r2 = 0.0
    for a in range(dim):
        R2 += (X[j, a] - X[i, a]) ** 2
        r2 += ((X[j, a] - X[i, a]) + (u[j, a] - u[i, a])) ** 2
    R = np.sqrt(R2)
    r = np.sqrt(r2)
    k_ij = 0.5 * (c[i] + c[j]) * (beta if R2 < face2 else 1.0)
    return k_ij * kernel_w(CUBIC_SPLINE, R, h, dim) * _stretch(X, u, i, j, R, r) / r


@nb.njit(parallel=True, cache=True)
def pair_bond_forces(X, u, volume, offsets, indices, c, beta, face2, h, f):
    """Internal force f_i [N] (N, dim) of central bond springs.

    ``c`` (N,) bond constant [Pa/m^dim... such that f is in N]; bonds shorter than
    sqrt(face2) (the face neighbours) are scaled by ``beta`` to make the lattice isotropic.
    """
    n, dim = X.shape
    for i in nb.prange(n):
        fi0 = 0.0
        fi1 = 0.0
        fi2 = 0.0
        for k in range(offsets[i], offsets[i + 1]):
            j = indices[k]
            mag = volume[i] * volume[j] * _spring_over_r(X, u, i, j, c, beta, face2, h, dim)
            for a in range(dim):
                v = mag * ((X[j, a] - X[i, a]) + (u[j, a] - u[i, a]))
                if a == 0:
                    fi0 += v
                elif a == 1:
                    fi1 += v
                else:
                    fi2 += v
        f[i, 0] = fi0
        f[i, 1] = fi1
        if dim == 3:
            f[i, 2] = fi2


@nb.njit(parallel=True, cache=True)
def pair_bond_virial_stress(X, u, volume, offsets, indices, c, beta, face2, h, sigma):
    """Virial stress sigma_i = 1/(2 V_i) sum_j f_ij (x) x_ij [Pa], (N, dim, dim)."""
    n, dim = X.shape
    for i in nb.prange(n):
        for a in range(dim):
            for b in range(dim):
                sigma[i, a, b] = 0.0
        for k in range(offsets[i], offsets[i + 1]):
            j = indices[k]
            mag = volume[j] * _spring_over_r(X, u, i, j, c, beta, face2, h, dim)
            for a in range(dim):
                for b in range(dim):
                    xa = (X[j, a] - X[i, a]) + (u[j, a] - u[i, a])
                    xb = (X[j, b] - X[i, b]) + (u[j, b] - u[i, b])
                    sigma[i, a, b] += 0.5 * mag * xa * xb


def pair_bond_constant(
    dim: int, plane: str, E: float, h: float, volume: float, dx: float, horizon: float
) -> tuple[float, float, float]:
    """Calibrate the pair-bond lattice: isotropic, with Young's modulus E.

    For a complete family the linearised bond model has
    C_abcd = (1/2) sum_j k_j V w_j R_j n_a n_b n_c n_d (energy density (1/4) sum_j k V w R s^2).
    On a cubic lattice only the face bonds (R = dx, along an axis) add to C11 alone, so scaling
    them by ``beta`` sets C11 = 3 C12 = 3 C44: the isotropic lattice, with lambda = G (Cauchy).
    Then ``c`` scales all bonds so the model's E matches. Returns (c, beta, nu_model);
    nu_model = 1/4 in 3-D and plane strain, 1/3 in plane stress.
    """
    r = int(np.ceil(horizon / dx))
    grid = np.stack(np.meshgrid(*[np.arange(-r, r + 1)] * dim, indexing="ij"), -1).reshape(-1, dim)
    vec = grid * dx
    R = np.linalg.norm(vec, axis=1)
    keep = (R > 0) & (R < horizon)
    vec, R = vec[keep], R[keep]
    w = kernel_w_many(CUBIC_SPLINE, R, h, dim)
    nrm = vec / R[:, None]
    face = R < 1.01 * dx
    c11 = 0.5 * volume * w * R * nrm[:, 0] ** 4
    c12 = 0.5 * volume * w * R * nrm[:, 0] ** 2 * nrm[:, 1] ** 2
    beta = (3 * c12[~face].sum() - c11[~face].sum()) / c11[face].sum()
    C11 = beta * c11[face].sum() + c11[~face].sum()
    C12 = c12.sum()
    if dim == 3:
        E1 = (C11 - C12) * (C11 + 2 * C12) / (C11 + C12)
        nu = C12 / (C11 + C12)
    elif plane == "stress":
        E1 = C11 - C12**2 / C11
        nu = C12 / C11
    else:  # plane strain: the 2-D moduli are the 3-D ones with eps_zz = 0
        nu2 = C12 / C11
        nu = nu2 / (1 + nu2)
        E1 = (C11 - C12**2 / C11) * (1 - nu**2)
    return E / E1, float(beta), float(nu)
