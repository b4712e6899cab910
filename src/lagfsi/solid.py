"""Elastic solid forces from bonded particles.

Default, *correspondence* (total-Lagrangian, kernel-corrected) model — Silling et al. 2007
(J. Elasticity 88:151), Bonet & Lok 1999, Ganzenmüller 2015 (CMAME 286:87):

    F_i = [sum_j V_j w_ij x_ij (x) X_ij] K_i^-1          deformation gradient, exact if affine
        (computed as F = I + H, H from displacement differences, to keep tiny strains exact)
    P_i = P(F_i)                                           first Piola-Kirchhoff stress
    f_i = sum_j V_i V_j w_ij (P_i K_i^-1 + P_j K_j^-1) X_ij       = -dW/dx_i
        - (alpha/2) sum_j V_i V_j w_ij E/|X_ij|^2 (d_i + d_j) x_ij/|x_ij|   hourglass control

with X_ij = X_j - X_i (reference), x_ij = x_j - x_i (current), d_i = (F_i X_ij - x_ij) . x_ij/|x_ij|
the bond's departure from the affine motion F_i predicts. The hourglass term (Ganzenmüller
2015, eq. 20) is a central pair force, zero for any affine motion, so it does not bias a
homogeneous static answer; it only stiffens the zero-energy (non-affine) modes.

Stress laws (``strain`` option): "svk" (default) St Venant-Kirchhoff, E = (F^T F - I)/2,
S = lambda tr(E) I + 2 G E, P = F S: Hooke's law at small strain, objective under rotation,
so the forces conserve angular momentum. "linear": eps = sym(F) - I,
sigma = lambda tr(eps) I + 2 G eps, P = sigma: exact Hooke, small rotations only.

Paper-literal *pair-bond* model: a central spring per bond,
f_i = sum_j V_i V_j c w_ij s_ij x_ij/|x_ij|, stretch s_ij = |x_ij|/|X_ij| - 1. Central forces
obey the Cauchy relation lambda = G, so nu is pinned (1/4 in 3-D and plane strain, 1/3 in plane
stress; validation.md §1) whatever c; c is calibrated so the model's E matches the material's.

All kernels gather: particle i writes only row i, and each pair term is computed with the
same operations in both rows (bitwise f_ij = -f_ji). Units: X, u [m], V [m^3 or m^2 t],
moduli [Pa], forces [N].
"""

from __future__ import annotations

import numba as nb
import numpy as np

from .kernels import CUBIC_SPLINE, kernel_w, kernel_w_many

STRAIN_SVK = 0
STRAIN_LINEAR = 1
STRAIN_KINDS = {"svk": STRAIN_SVK, "linear": STRAIN_LINEAR}


@nb.njit(parallel=True, cache=True)
def displacement_gradient(X, u, volume, offsets, indices, Kinv, h, H):
    """H_i = F_i - I = [sum_j V_j w_ij (u_j - u_i) (x) X_ij] K_i^-1, (N, dim, dim), into ``H``.

    Summing displacement differences, not positions, keeps strains of 1e-9 exact in float64
    (F - I would cancel to round-off).
    """
    F = H
    n, dim = X.shape
    for i in nb.prange(n):
        for a in range(dim):
            for b in range(dim):
                F[i, a, b] = 0.0
        for k in range(offsets[i], offsets[i + 1]):
            j = indices[k]
            r2 = 0.0
            for a in range(dim):
                r2 += (X[j, a] - X[i, a]) ** 2
            w = kernel_w(CUBIC_SPLINE, np.sqrt(r2), h, dim) * volume[j]
            for a in range(dim):
                ua = u[j, a] - u[i, a]
                for b in range(dim):
                    F[i, a, b] += w * ua * (X[j, b] - X[i, b])
        for a in range(dim):  # F_i <- M_i K_i^-1, row by row, no temporaries
            m0 = F[i, a, 0]
            m1 = F[i, a, 1]
            m2 = F[i, a, 2] if dim == 3 else 0.0
            for b in range(dim):
                v = m0 * Kinv[i, 0, b] + m1 * Kinv[i, 1, b]
                if dim == 3:
                    v += m2 * Kinv[i, 2, b]
                F[i, a, b] = v


@nb.njit(cache=True, inline="always")
def _pk1(H, i, lam, G, strain, S, E):
    """First Piola-Kirchhoff stress of particle i into S (3, 3), from H = F - I; E is scratch."""
    dim = H.shape[1]
    tr = 0.0
    for a in range(dim):
        for b in range(dim):
            if strain == STRAIN_LINEAR:
                E[a, b] = 0.5 * (H[i, a, b] + H[i, b, a])
            else:  # Green strain (H + H^T + H^T H)/2
                c = 0.0
                for k in range(dim):
                    c += H[i, k, a] * H[i, k, b]
                E[a, b] = 0.5 * (H[i, a, b] + H[i, b, a] + c)
        tr += E[a, a]
    for a in range(dim):
        for b in range(dim):
            E[a, b] = 2.0 * G * E[a, b] + (lam * tr if a == b else 0.0)
    if strain == STRAIN_LINEAR:
        for a in range(dim):
            for b in range(dim):
                S[a, b] = E[a, b]
        return
    for a in range(dim):  # P = F S2 = S2 + H S2
        for b in range(dim):
            c = E[a, b]
            for k in range(dim):
                c += H[i, a, k] * E[k, b]
            S[a, b] = c


@nb.njit(parallel=True, cache=True)
def stress_times_kinv(H, Kinv, lam, G, strain, P, A):
    """P_i = P(I + H_i) and A_i = P_i K_i^-1 for every particle (written into P, A)."""
    n, dim = H.shape[0], H.shape[1]
    for i in nb.prange(n):
        S = np.empty((3, 3))
        E = np.empty((3, 3))
        _pk1(H, i, lam[i], G[i], strain, S, E)
        for a in range(dim):
            for b in range(dim):
                P[i, a, b] = S[a, b]
                c = 0.0
                for k in range(dim):
                    c += S[a, k] * Kinv[i, k, b]
                A[i, a, b] = c


@nb.njit(parallel=True, cache=True)
def correspondence_forces(X, u, volume, offsets, indices, H, A, E, h, alpha, f):
    """Internal force f_i [N] (N, dim) of the correspondence model with hourglass control."""
    n, dim = X.shape
    for i in nb.prange(n):
        fi0 = 0.0
        fi1 = 0.0
        fi2 = 0.0
        for k in range(offsets[i], offsets[i + 1]):
            j = indices[k]
            R2 = 0.0
            r2 = 0.0
            for a in range(dim):
                R2 += (X[j, a] - X[i, a]) ** 2
                r2 += ((X[j, a] - X[i, a]) + (u[j, a] - u[i, a])) ** 2
            R = np.sqrt(R2)
            r = np.sqrt(r2)
            vvw = volume[i] * volume[j] * kernel_w(CUBIC_SPLINE, R, h, dim)
            # hourglass: summed departure of the bond from both particles' affine predictions
            dsum = 0.0
            for a in range(dim):
                ua = u[j, a] - u[i, a]
                pi = 0.0
                pj = 0.0
                for b in range(dim):
                    pi += H[i, a, b] * (X[j, b] - X[i, b])
                    pj += H[j, a, b] * (X[j, b] - X[i, b])
                # (F_i X_ij - x_ij) = H_i X_ij - u_ij: no cancellation at tiny strain
                dsum += ((pi - ua) + (pj - ua)) * ((X[j, a] - X[i, a]) + ua)
            hg = -0.5 * alpha * vvw * 0.5 * (E[i] + E[j]) / R2 * dsum / (r * r)
            for a in range(dim):
                ti = 0.0
                tj = 0.0
                for b in range(dim):
                    ti += A[i, a, b] * (X[j, b] - X[i, b])
                    tj += A[j, a, b] * (X[j, b] - X[i, b])
                xa = (X[j, a] - X[i, a]) + (u[j, a] - u[i, a])
                v = vvw * (ti + tj) + hg * xa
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
            R2 = 0.0
            r2 = 0.0
            for a in range(dim):
                R2 += (X[j, a] - X[i, a]) ** 2
                r2 += ((X[j, a] - X[i, a]) + (u[j, a] - u[i, a])) ** 2
            R = np.sqrt(R2)
            r = np.sqrt(r2)
            s = _stretch(X, u, i, j, R, r)
            k_ij = 0.5 * (c[i] + c[j]) * (beta if R2 < face2 else 1.0)
            mag = volume[i] * volume[j] * k_ij * kernel_w(CUBIC_SPLINE, R, h, dim) * s / r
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
            R2 = 0.0
            r2 = 0.0
            for a in range(dim):
                R2 += (X[j, a] - X[i, a]) ** 2
                r2 += ((X[j, a] - X[i, a]) + (u[j, a] - u[i, a])) ** 2
            R = np.sqrt(R2)
            r = np.sqrt(r2)
            k_ij = 0.5 * (c[i] + c[j]) * (beta if R2 < face2 else 1.0)
            mag = (
                volume[j]
                * k_ij
                * kernel_w(CUBIC_SPLINE, R, h, dim)
                * _stretch(X, u, i, j, R, r)
                / r
            )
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
