"""Second-order correspondence: a quadratic fit over each bond family, and the energy of a cube.

Each particle i fits its family's displacement differences with a full quadratic,

    u_j - u_i ~ D_i p(X_ij),   p(X) = (X_a, then X_a X_b / (1 + [a = b])) (nq = 5 in 2-D, 9 in 3-D),
    D_i = N_i M_i^-1,  N_i = sum_j w'_ij (u_j - u_i) (x) p_ij,  M_i = sum_j w'_ij p_ij (x) p_ij,

weights w'_ij = V_j w_ij / |X_ij|^2 (w the cubic spline of the bond). The first dim columns of
D_i are the displacement gradient H_i = F_i - I, the others the second gradient
G_i,a = d F_i / d X_a: both exact for any quadratic displacement, at free surfaces too (a
moving least-squares derivative; Liu, Li & Belytschko 1997, CMAME 143:113; the peridynamic
differential operator of Madenci, Barut & Futch 2016, CMAME 304:408, is the same fit).

The energy integrates each particle's cube (side s = dx) with F varying linearly across it:
for a quadratic stress law psi (St Venant-Kirchhoff is quadratic in the Green strain),

    W_i = V_i [psi(E_i) + (s^2/12) sum_a psi(E'_a)],   E'_a = sym(F_i^T G_i,a)  (svk)
                                                       E'_a = sym(G_i,a)        (linear),

exact for a linearly varying strain (pure bending): the particle-centre sum alone misses
1/n^2 of the bending stiffness of a member n particles thick. Hourglass control penalises the
residual of the fit, W_hg,i = (alpha/4) E_i V_i sum_j w'_ij |D_i p_ij - u_ij|^2, which vanishes
for any quadratic field (so it does not stiffen bending) and, because D_i minimises it, adds
no term through D_i. The forces are the exact gradient f = -dW/du:

    f_i = sum_j V_i w'_ij [Z_i p(X_ij) - Z_j p(-X_ij) + (alpha/2)(E_i + E_j)(u_j - u_i)],
    Z_i = T_i M_i^-1 - (alpha/2) E_i D_i,   T_i = dpsi_i/dD_i (dim, nq) the stress and hyperstress,

so energy is conserved by the integrator and, every term being objective, angular momentum too.
A family too flat for a quadratic (fewer than three layers of particles in some direction:
a member one or two particles thick, a sharp corner) falls back to the linear fit (G = 0)
with the same weights, and the model reports how many particles did (:func:`fit_inverse`).

Gather-only, as the first-order kernels (:mod:`lagfsi.solid.correspondence`). SI units.
"""

from __future__ import annotations

import functools

import numba as nb
import numpy as np

from .correspondence import FAST, STRAIN_LINEAR
from .fracture import stretched
from .quadratic_fit import MAX_CONDITION, fit_inverse, n_basis, quadratic_pairs, refit_rows
from .quadratic_fit import basis as _basis
from .quadratic_stress import plane_stress_kernel, solid_stress_kernel

__all__ = ["MAX_CONDITION", "fit_inverse", "n_basis", "quadratic_pairs", "refit_rows"]

#: Particles per parallel chunk: the kernels' small scratch arrays are allocated per chunk.
CHUNK = 256


def fit(X, u, volume, offsets, indices, Minv, D, H=None, stretch_test=None) -> int:
    """D_i = [sum_j w'_ij (u_j - u_i) (x) p(X_ij)] M_i^-1 into ``D`` (N, dim, nq): H_i in the
    first dim columns, the second gradient after (module docstring); and H_i alone into ``H``
    (N, dim, dim) if given. u (N, dim) [m]. ``stretch_test`` (lim2, hit, row_hit): also the
    fracture criterion in the same pass (as in
    :func:`lagfsi.solid.correspondence.displacement_gradient`); returns the bonds it marked."""
    dim = X.shape[1]
    H = np.zeros((0, dim, dim)) if H is None else H
    if stretch_test is None:
        return _kernels(dim)[0](X, u, volume, offsets, indices, Minv, D, H, _NO_F, _NO_U8,
                                _NO_U8)  # fmt: skip
    return _fit_kernel(dim, True)(X, u, volume, offsets, indices, Minv, D, H, *stretch_test)


_NO_F = np.zeros(0)
_NO_U8 = np.zeros(0, np.uint8)


def forces(X, u, volume, offsets, indices, Z, Eh, alpha, f) -> None:
    """f_i = sum_j V_i w'_ij [Z_i p(X_ij) - Z_j p(-X_ij) + (alpha/2)(Eh_i + Eh_j) u_ij] [N]
    into ``f`` (N, dim): -dW/du of the elastic, cube and hourglass energy."""
    _kernels(X.shape[1])[1](X, u, volume, offsets, indices, Z, Eh, alpha, f)


@nb.njit(cache=True, inline="always")
def _acc2(t, a, d0, d1, d2):
    """t + a p(X), 2-D (d2 unused): the fit's moment row of one component."""
    return (t[0] + a * d0, t[1] + a * d1, t[2] + a * (0.5 * d0 * d0),
            t[3] + a * (0.5 * d1 * d1), t[4] + a * (d0 * d1))  # fmt: skip


@nb.njit(cache=True, inline="always")
def _acc3(t, a, d0, d1, d2):
    """t + a p(X), 3-D."""
    return (t[0] + a * d0, t[1] + a * d1, t[2] + a * d2, t[3] + a * (0.5 * d0 * d0),
            t[4] + a * (0.5 * d1 * d1), t[5] + a * (0.5 * d2 * d2), t[6] + a * (d0 * d1),
            t[7] + a * (d0 * d2), t[8] + a * (d1 * d2))  # fmt: skip


@nb.njit(cache=True, inline="always")
def _back2(Z, j, c, d0, d1, d2):
    """Z_j p(-X) of component c, 2-D: the linear columns change sign, the quadratic ones
    (even in X) do not."""
    return (-Z[j, c, 0] * d0 - Z[j, c, 1] * d1 + Z[j, c, 2] * (0.5 * d0 * d0)
            + Z[j, c, 3] * (0.5 * d1 * d1) + Z[j, c, 4] * (d0 * d1))  # fmt: skip


@nb.njit(cache=True, inline="always")
def _back3(Z, j, c, d0, d1, d2):
    """Z_j p(-X) of component c, 3-D."""
    return (-Z[j, c, 0] * d0 - Z[j, c, 1] * d1 - Z[j, c, 2] * d2
            + Z[j, c, 3] * (0.5 * d0 * d0) + Z[j, c, 4] * (0.5 * d1 * d1)
            + Z[j, c, 5] * (0.5 * d2 * d2) + Z[j, c, 6] * (d0 * d1) + Z[j, c, 7] * (d0 * d2)
            + Z[j, c, 8] * (d1 * d2))  # fmt: skip


@nb.njit(cache=True, inline="always")
def _dot(z, m):
    """z . m of two nq-tuples."""
    s = 0.0
    for a in range(len(z)):
        s += z[a] * m[a]
    return s


@nb.njit(cache=True, inline="always")
def _row2(Z, i, c):
    return (Z[i, c, 0], Z[i, c, 1], Z[i, c, 2], Z[i, c, 3], Z[i, c, 4])


@nb.njit(cache=True, inline="always")
def _row3(Z, i, c):
    return (Z[i, c, 0], Z[i, c, 1], Z[i, c, 2], Z[i, c, 3], Z[i, c, 4], Z[i, c, 5], Z[i, c, 6],
            Z[i, c, 7], Z[i, c, 8])  # fmt: skip


@functools.cache
def _fit_kernel(dim: int, test: bool):
    """The fit's bond kernel compiled for ``dim``: a row's sums are tuples of scalars (kept in
    registers), the basis written out per dimension (_acc2/3); ``test``: with the fracture
    stretch test in the same pass (lagfsi.solid.fracture.over_stretched, the same sums)."""
    NQ = n_basis(dim)
    three = dim == 3
    acc = _acc3 if three else _acc2
    zero = (0.0,) * NQ

    @nb.njit(parallel=True, cache=True, fastmath=set(FAST))
    def fit_kernel(X, u, volume, offsets, indices, Minv, D, H, lim2, hit, row_hit):
        with_h = H.shape[0] > 0
        total = 0
        for i in nb.prange(X.shape[0]):
            xi0, xi1, xi2 = X[i, 0], X[i, 1], (X[i, 2] if three else 0.0)
            ui0, ui1, ui2 = u[i, 0], u[i, 1], (u[i, 2] if three else 0.0)
            lim = lim2[i] if test else 0.0
            if lim < 0.0:  # a ghost
                lim = np.inf
            marked = 0
            n0 = n1 = n2 = zero
            for k in range(offsets[i], offsets[i + 1]):
                j = indices[k]
                d0 = X[j, 0] - xi0
                d1 = X[j, 1] - xi1
                d2 = X[j, 2] - xi2 if three else 0.0
                R2 = d0 * d0 + d1 * d1 + d2 * d2
                w = volume[j] / R2
                a0 = u[j, 0] - ui0
                a1 = u[j, 1] - ui1
                n0 = acc(n0, w * a0, d0, d1, d2)
                n1 = acc(n1, w * a1, d0, d1, d2)
                a2 = 0.0
                if three:
                    a2 = u[j, 2] - ui2
                    n2 = acc(n2, w * a2, d0, d1, d2)
                lim_ij = lim if not test or lim2[j] >= 0.0 else np.inf  # a ghost's: never
                if test and stretched(d0, d1, d2, a0, a1, a2, lim_ij, R2):
                    hit[k] = 1
                    marked += 1
            if test and marked:
                row_hit[i] = 1
            total += marked
            for b in range(NQ):
                s0 = s1 = s2 = 0.0
                for a in range(NQ):
                    m = Minv[i, a, b]
                    s0 += n0[a] * m
                    s1 += n1[a] * m
                    s2 += n2[a] * m
                D[i, 0, b] = s0
                D[i, 1, b] = s1
                if three:
                    D[i, 2, b] = s2
                if with_h and b < dim:
                    H[i, 0, b] = s0
                    H[i, 1, b] = s1
                    if three:
                        H[i, 2, b] = s2
        return total

    return fit_kernel


@functools.cache
def _kernels(dim: int):
    """The fit (without the stretch test) and the forces' bond kernel compiled for ``dim``:
    a row's sums are tuples of scalars (kept in registers), the basis written out per
    dimension (_acc2/3, _back2/3); the forces sum Z_i p(X_ij) as Z_i (sum_j w_ij p(X_ij))."""
    three = dim == 3
    back, row, acc = (_back3, _row3, _acc3) if three else (_back2, _row2, _acc2)
    zero = (0.0,) * n_basis(dim)

    @nb.njit(parallel=True, cache=True, fastmath=set(FAST))
    def forces_kernel(X, u, volume, offsets, indices, Z, Eh, alpha, f):
        for i in nb.prange(X.shape[0]):
            xi0, xi1, xi2 = X[i, 0], X[i, 1], (X[i, 2] if three else 0.0)
            ui0, ui1, ui2 = u[i, 0], u[i, 1], (u[i, 2] if three else 0.0)
            ei = Eh[i]
            f0 = f1 = f2 = 0.0
            mom = zero  # sum_j w'_ij p(X_ij): Z_i's terms summed once, after the loop
            for k in range(offsets[i], offsets[i + 1]):
                j = indices[k]
                d0 = X[j, 0] - xi0
                d1 = X[j, 1] - xi1
                d2 = X[j, 2] - xi2 if three else 0.0
                w = volume[j] / (d0 * d0 + d1 * d1 + d2 * d2)
                mom = acc(mom, w, d0, d1, d2)
                hg = 0.5 * alpha * (ei + Eh[j])
                f0 += w * (hg * (u[j, 0] - ui0) - back(Z, j, 0, d0, d1, d2))
                f1 += w * (hg * (u[j, 1] - ui1) - back(Z, j, 1, d0, d1, d2))
                if three:
                    f2 += w * (hg * (u[j, 2] - ui2) - back(Z, j, 2, d0, d1, d2))
            vi = volume[i]
            f[i, 0] = vi * (f0 + _dot(row(Z, i, 0), mom))
            f[i, 1] = vi * (f1 + _dot(row(Z, i, 1), mom))
            if three:
                f[i, 2] = vi * (f2 + _dot(row(Z, i, 2), mom))

    return _fit_kernel(dim, False), forces_kernel


def generalized_stress(D, Minv, lam, G, size, strain, alpha, Eh, Pextra, Z) -> None:
    """Z_i = T_i M_i^-1 - (alpha/2) Eh_i D_i into ``Z`` (N, dim, nq): the stress term of the
    forces (module docstring), from the fit D (N, dim, nq). ``Eh`` (N,) [Pa]: Young's modulus
    where the particle's own energy counts, 0 for a ghost of a condition at a face (its Z is
    then 0). ``Pextra`` (N, dim, dim) [Pa]: a stress added to P (Kelvin-Voigt), or (0, dim,
    dim). lam, G (N,) [Pa]; size (N,) the cube side s [m]; strain: STRAIN_SVK or _LINEAR."""
    _stress_kernels(D.shape[1], strain != STRAIN_LINEAR)[0](
        D, Minv, lam, G, size, alpha, Eh, Pextra, Z
    )


def energies(X, u, volume, offsets, indices, D, lam, G, size, strain, alpha, Eh, out) -> None:
    """Each particle's energy W_i [J] into ``out`` (N,): elastic, cube correction and
    hourglass (module docstring); 0 where Eh = 0 (a ghost). D from :func:`fit` at the same u."""
    _stress_kernels(X.shape[1], strain != STRAIN_LINEAR)[1](
        X, u, volume, offsets, indices, D, lam, G, size, alpha, Eh, out
    )


@functools.cache
def _stress_kernels(dim: int, svk: bool, scalar: bool = True):
    """The per-particle stress and energy kernels for ``dim`` and the stress law (St
    Venant-Kirchhoff if ``svk``, else linear), with constant loop bounds; ``scalar`` False:
    the generic stress kernel (small matrices in scratch arrays), which the kernels written
    in scalars (:mod:`lagfsi.solid.quadratic_stress`, faster) are tested against."""
    NQ = n_basis(dim)
    # COL[a, b]: the column of D holding u_k,ab
    COL = np.zeros((dim, dim), np.int64)
    for q, (a, b) in enumerate(quadratic_pairs(dim)):
        COL[a, b] = COL[b, a] = dim + q

    @nb.njit(cache=True, inline="always")
    def pk2(Et, lam, g, S):
        """S = lam tr(E) I + 2 G E; returns psi = S:E / 2 [Pa]."""
        tr = 0.0
        for a in range(dim):
            tr += Et[a, a]
        psi = 0.0
        for a in range(dim):
            for b in range(dim):
                S[a, b] = 2.0 * g * Et[a, b] + (lam * tr if a == b else 0.0)
                psi += 0.5 * S[a, b] * Et[a, b]
        return psi

    @nb.njit(cache=True, inline="always")
    def cell(D, i, lam, g, s2, Pextra, T, F, Et, S, Ga):
        """T = d psi_i / d D_i (dim, nq) [Pa], plus Pextra on P; returns psi_i [Pa]."""
        for a in range(dim):
            for b in range(dim):
                F[a, b] = D[i, a, b] + (1.0 if a == b else 0.0)
        for a in range(dim):
            for b in range(dim):
                if svk:
                    e = 0.0
                    for c in range(dim):
                        e += F[c, a] * F[c, b]
                    Et[a, b] = 0.5 * (e - (1.0 if a == b else 0.0))
                else:
                    Et[a, b] = 0.5 * (D[i, a, b] + D[i, b, a])
        psi = pk2(Et, lam, g, S)
        for a in range(dim):
            for b in range(dim):
                t = S[a, b]
                if svk:
                    t = 0.0
                    for c in range(dim):
                        t += F[a, c] * S[c, b]
                if Pextra.shape[0] > 0:
                    t += Pextra[i, a, b]
                T[a, b] = t
            for b in range(dim, NQ):
                T[a, b] = 0.0
        if s2 == 0.0:
            return psi
        # the cube's correction (s^2/12) sum_a psi(E'_a), E'_a = sym(F^T G_a), G_a[k, b] = u_k,ab
        c12 = s2 / 12.0
        for a in range(dim):
            for k in range(dim):
                for b in range(dim):
                    Ga[k, b] = D[i, k, COL[a, b]]
            for x in range(dim):
                for y in range(dim):
                    if svk:
                        e = 0.0
                        for k in range(dim):
                            e += F[k, x] * Ga[k, y] + F[k, y] * Ga[k, x]
                        Et[x, y] = 0.5 * e
                    else:
                        Et[x, y] = 0.5 * (Ga[x, y] + Ga[y, x])
            psi += c12 * pk2(Et, lam, g, S)
            # d/dG_a: c F S' (svk) or c S', into the columns of u_k,ay; d/dF: c G_a S' (svk)
            for x in range(dim):
                for y in range(dim):
                    t = S[x, y]
                    if svk:
                        t = 0.0
                        r = 0.0
                        for k in range(dim):
                            t += F[x, k] * S[k, y]
                            r += Ga[x, k] * S[k, y]
                        T[x, y] += c12 * r
                    T[x, COL[a, y]] += c12 * t
        return psi

    @nb.njit(parallel=True, cache=True, fastmath=set(FAST))
    def stress(D, Minv, lam, G, size, alpha, Eh, Pextra, Z):
        n = D.shape[0]
        for chunk in nb.prange((n + CHUNK - 1) // CHUNK):
            T = np.empty((dim, NQ))
            F = np.empty((dim, dim))
            Et = np.empty((dim, dim))
            S = np.empty((dim, dim))
            Ga = np.empty((dim, dim))
            for i in range(chunk * CHUNK, min(n, (chunk + 1) * CHUNK)):
                if Eh[i] == 0.0:
                    Z[i] = 0.0
                    continue
                cell(D, i, lam[i], G[i], size[i] ** 2, Pextra, T, F, Et, S, Ga)
                for a in range(dim):
                    for b in range(NQ):
                        z = -0.5 * alpha * Eh[i] * D[i, a, b]
                        for c in range(NQ):
                            z += T[a, c] * Minv[i, c, b]
                        Z[i, a, b] = z

    @nb.njit(parallel=True, cache=True)
    def energy(X, u, volume, offsets, indices, D, lam, G, size, alpha, Eh, out):
        n = X.shape[0]
        none = np.zeros((0, dim, dim))
        for i in nb.prange(n):
            if Eh[i] == 0.0:
                out[i] = 0.0
                continue
            T = np.empty((dim, NQ))
            F = np.empty((dim, dim))
            Et = np.empty((dim, dim))
            S = np.empty((dim, dim))
            Ga = np.empty((dim, dim))
            psi = cell(D, i, lam[i], G[i], size[i] ** 2, none, T, F, Et, S, Ga)
            d = np.zeros(3)
            p = np.empty(NQ)
            hg = 0.0
            for k in range(offsets[i], offsets[i + 1]):
                j = indices[k]
                for a in range(dim):
                    d[a] = X[j, a] - X[i, a]
                r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
                _basis(d[0], d[1], d[2], dim == 3, p)
                for c in range(dim):
                    e = -(u[j, c] - u[i, c])
                    for a in range(NQ):
                        e += D[i, c, a] * p[a]
                    hg += volume[j] / r2 * e * e
            out[i] = volume[i] * (psi + 0.25 * alpha * Eh[i] * hg)

    if scalar:
        stress = (plane_stress_kernel if dim == 2 else solid_stress_kernel)(svk)
    return stress, energy
