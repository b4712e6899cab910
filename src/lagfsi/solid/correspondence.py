"""Elastic solid forces from bonded particles.

Default, *correspondence* (total-Lagrangian, kernel-corrected) model — Silling et al. 2007
(J. Elasticity 88:151), Bonet & Lok 1999, Ganzenmüller 2015 (CMAME 286:87):

    F_i = [sum_j V_j w_ij x_ij (x) X_ij] K_i^-1          deformation gradient, exact if affine
        (computed as F = I + H, H from displacement differences, to keep tiny strains exact)
    P_i = P(F_i)                                           first Piola-Kirchhoff stress
    f_i = -dW/dx_i,  W = sum_i V_i psi(F_i) + W_hg,
    W_hg = (alpha/4) sum_i sum_j c_ij |e_ij^i|^2,  e_ij^i = F_i X_ij - x_ij,  c_ij = V_i V_j w_ij E_ij/|X_ij|^2,
    f_i = sum_j V_i V_j w_ij (A_i + A_j) X_ij - (alpha/2) sum_j c_ij (e_ij^i + e_ij^j),
    A_i = (P_i + P_hg,i) K_i^-1,  P_hg,i = (alpha/2) sum_j V_j w_ij E_ij/|X_ij|^2 e_ij^i (x) X_ij,

with X_ij = X_j - X_i (reference), x_ij = x_j - x_i (current). Hourglass control is an energy
penalty on each bond's departure from the affine motion its end particle's F predicts: the
direct term is Ganzenmüller's (2015, eq. 20) without the projection on the bond, and the P_hg
term is its exact derivative through F, which makes the forces conservative (undamped
vibrations keep their energy, tested) as well as objective (|e| is rotation invariant: angular
momentum is conserved). It vanishes for any affine motion, so it does not bias a homogeneous
static answer; it only stiffens the zero-energy (non-affine) modes.

Stress laws (``strain`` option): "svk" (default) St Venant-Kirchhoff, E = (F^T F - I)/2,
S = lambda tr(E) I + 2 G E, P = F S: Hooke's law at small strain, objective under rotation,
so the forces conserve angular momentum. "linear": eps = sym(F) - I,
sigma = lambda tr(eps) I + 2 G eps, P = sigma: exact Hooke, small rotations only.

The paper-literal *pair-bond* model (central springs) is in :mod:`lagfsi.solid.pair_bond`.

All kernels gather: particle i writes only row i, and each pair term is computed with the
same operations in both rows (bitwise f_ij = -f_ji). Units: X, u [m], V [m^3 or m^2 t],
moduli [Pa], forces [N].
"""

from __future__ import annotations

import functools
import typing
from typing import Literal

import numba as nb
import numpy as np

from ..core import CUBIC_SPLINE, kernel_w
from .fracture import stretched

#: LLVM's fast-math flags for the two bond loops: fused multiply-adds, reassociated sums (the
#: nine-term reductions vectorize) and reciprocals; 1.5x per step on a 3-D block of 109 bonds
#: per particle (docs/benchmarks.md). Not 'nnan'/'ninf': an unbreakable particle's stretch
#: limit is inf, and a run that goes unstable must still show its NaN to the checks. Each row
#: is still summed by one thread in a fixed order: the same answer whatever the thread count.
FAST = frozenset({"contract", "reassoc", "arcp", "nsz"})

STRAIN_SVK = 0
STRAIN_LINEAR = 1
#: The stress laws by name, as SolidOptions.strain takes them.
StrainName = Literal["svk", "linear"]
STRAIN_KINDS = dict(zip(typing.get_args(StrainName), (STRAIN_SVK, STRAIN_LINEAR), strict=True))


@nb.njit(cache=True, inline="always")
def _bond_weight(X, i, j, h, dim):
    """w_ij = W(|X_j - X_i|, h), the cubic spline of the reference bond length."""
    R2 = 0.0
    for a in range(dim):
        R2 += (X[j, a] - X[i, a]) ** 2
    return kernel_w(CUBIC_SPLINE, np.sqrt(R2), h, dim)


@nb.njit(parallel=True, cache=True)
def bond_weights(X, offsets, indices, h):
    """The influence weight w_ij = W(|X_ij|, h) of every bond (M,) [1/m^dim], computed once:
    the bond loops then skip a square root and the kernel polynomial (2.8x on the gradient).
    The model stores them compactly (:func:`weight_classes`)."""
    n, dim = X.shape
    w = np.empty(indices.shape[0])
    for i in nb.prange(n):
        for k in range(offsets[i], offsets[i + 1]):
            w[k] = _bond_weight(X, i, indices[k], h, dim)
    return w


@nb.njit(cache=True)
def _distinct_weights(X, offsets, indices, h):
    """The distinct values of :func:`bond_weights`, sorted (K,): a set, not a sort of all M."""
    n, dim = X.shape
    seen = set()
    for i in range(n):
        for k in range(offsets[i], offsets[i + 1]):
            seen.add(_bond_weight(X, i, indices[k], h, dim))
    out = np.empty(len(seen))
    m = 0
    for w in seen:
        out[m] = w
        m += 1
    out.sort()
    return out


@nb.njit(parallel=True, cache=True)
def _classify_weights(X, offsets, indices, h, table, cls):
    """cls[k] = the index of bond k's weight in ``table`` (binary search; exact match)."""
    n, dim = X.shape
    for i in nb.prange(n):
        for k in range(offsets[i], offsets[i + 1]):
            cls[k] = np.searchsorted(table, _bond_weight(X, i, indices[k], h, dim))


def weight_classes(X, offsets, indices, h) -> tuple[np.ndarray, np.ndarray]:
    """The bond weights w_ij = W(|X_ij|, h) of :func:`bond_weights` as (table (K,) float64 of
    the distinct values, class (M,) with w = table[class]): uint8 for K <= 256, uint16 for
    K <= 65536, else int32. A lattice has 3 bond lengths in 3-D (each in a few rounding
    variants of X_j - X_i: 12 values on a 5^3 block), so each bond costs 1 byte instead of 8; the kernels read table[class[k]], the very same float64 values,
    so results are bit for bit those of the full array. Built without an (M,) float temporary."""
    table = _distinct_weights(X, offsets, indices, h)
    kind = np.uint8 if table.size <= 256 else np.uint16 if table.size <= 65536 else np.int32
    cls = np.empty(indices.shape[0], kind)
    _classify_weights(X, offsets, indices, h, table, cls)
    return table, cls


@nb.njit(parallel=True, cache=True)
def hourglass_tensor(X, volume, offsets, indices, E, h):
    """C_i = sum_j V_j w_ij E_ij / |X_ij|^2 X_ij (x) X_ij [Pa m^dim / m^... ], (N, dim, dim): the
    static moment the hourglass energy needs (E_ij the mean Young's modulus of the pair)."""
    n, dim = X.shape
    C = np.zeros((n, dim, dim))
    for i in nb.prange(n):
        for k in range(offsets[i], offsets[i + 1]):
            j = indices[k]
            R2 = 0.0
            for a in range(dim):
                R2 += (X[j, a] - X[i, a]) ** 2
            c = volume[j] * kernel_w(CUBIC_SPLINE, np.sqrt(R2), h, dim) * 0.5 * (E[i] + E[j]) / R2
            for a in range(dim):
                for b in range(dim):
                    C[i, a, b] += c * (X[j, a] - X[i, a]) * (X[j, b] - X[i, b])
    return C


def displacement_gradient(
    X, u, volume, offsets, indices, wtab, wcls, Kinv, E, H, M, stretch_test=None, rows=None
) -> int:
    """H_i = F_i - I = [sum_j V_j w_ij (u_j - u_i) (x) X_ij] K_i^-1 into ``H`` (N, dim, dim),
    and the hourglass moment M_i = sum_j V_j w_ij E_ij/|X_ij|^2 (u_j - u_i) (x) X_ij into ``M``.

    Summing displacement differences, not positions, keeps strains of 1e-9 exact in float64
    (F - I would cancel to round-off). X, u (N, dim) [m]; volume (N,); bond CSR (offsets,
    indices) with weights wtab[wcls[k]]; Kinv (N, dim, dim); E (N,) [Pa].

    ``stretch_test`` (lim2 (N,), hit (M,), row_hit (N,)): also the fracture criterion of
    :func:`lagfsi.solid.fracture.over_stretched`, in the same pass over the bonds (it reads
    the same X_j, u_j); returns how many bonds it marked (0 without it).

    ``rows`` (N',) int: only these rows, the others keep their values (after bonds broke, the
    rows that lost some: H_i and M_i depend on row i's bonds alone). Not with a test.
    """
    if rows is not None:
        only = np.zeros(X.shape[0], np.uint8)
        only[rows] = 1
        _gradient_kernel(X.shape[1], False, True)(X, u, volume, offsets, indices, wtab, wcls,
                                                  Kinv, E, H, M, _NO_F, _NO_U8, only)  # fmt: skip
        return 0
    if stretch_test is None:
        _gradient_kernel(X.shape[1], False)(X, u, volume, offsets, indices, wtab, wcls, Kinv,
                                            E, H, M, _NO_F, _NO_U8, _NO_U8)  # fmt: skip
        return 0
    return _gradient_kernel(X.shape[1], True)(X, u, volume, offsets, indices, wtab, wcls, Kinv,
                                              E, H, M, *stretch_test)  # fmt: skip


_NO_F = np.zeros(0)
_NO_U8 = np.zeros(0, np.uint8)


@functools.cache
def _gradient_kernel(dim: int, test: bool, subset: bool = False):
    """:func:`displacement_gradient` compiled for ``dim``: the z terms are not computed in 2-D
    (a constant, not a test per bond), and row i's values are loaded once per row (loads inside
    the bond loop are not hoisted: they may alias the outputs); ``test``: with the stretch
    test (folded away at compile time without it)."""
    three = dim == 3

    @nb.njit(parallel=True, cache=True, fastmath=set(FAST))
    def gradient(X, u, volume, offsets, indices, wtab, wcls, Kinv, E, H, M, lim2, hit, row_hit):
        total = 0
        for i in nb.prange(X.shape[0]):
            if subset and row_hit[i] == 0:
                continue
            lim = lim2[i] if test else 0.0
            if lim < 0.0:  # a ghost
                lim = np.inf
            marked = 0
            xi0, xi1, xi2 = X[i, 0], X[i, 1], (X[i, 2] if three else 0.0)
            ui0, ui1, ui2 = u[i, 0], u[i, 1], (u[i, 2] if three else 0.0)
            half_ei = 0.5 * E[i]
            m00 = m01 = m02 = m10 = m11 = m12 = m20 = m21 = m22 = 0.0
            q00 = q01 = q02 = q10 = q11 = q12 = q20 = q21 = q22 = 0.0
            for k in range(offsets[i], offsets[i + 1]):
                j = indices[k]
                d0 = X[j, 0] - xi0
                d1 = X[j, 1] - xi1
                d2 = X[j, 2] - xi2 if three else 0.0
                w = wtab[wcls[k]] * volume[j]
                R2 = d0 * d0 + d1 * d1 + d2 * d2
                g = w * (half_ei + 0.5 * E[j]) / R2
                a0 = u[j, 0] - ui0
                a1 = u[j, 1] - ui1
                m00 += w * a0 * d0
                m01 += w * a0 * d1
                m10 += w * a1 * d0
                m11 += w * a1 * d1
                q00 += g * a0 * d0
                q01 += g * a0 * d1
                q10 += g * a1 * d0
                q11 += g * a1 * d1
                if three:
                    a2 = u[j, 2] - ui2
                    m02 += w * a0 * d2
                    m12 += w * a1 * d2
                    m20 += w * a2 * d0
                    m21 += w * a2 * d1
                    m22 += w * a2 * d2
                    q02 += g * a0 * d2
                    q12 += g * a1 * d2
                    q20 += g * a2 * d0
                    q21 += g * a2 * d1
                    q22 += g * a2 * d2
                if test:  # written for every bond, without a branch: the loop vectorizes
                    a2 = u[j, 2] - ui2 if three else 0.0
                    # a ghost's bonds never break (its limit is negative: fracture.Breaker)
                    lim_ij = lim if lim2[j] >= 0.0 else np.inf
                    over = stretched(d0, d1, d2, a0, a1, a2, lim_ij, R2)
                    hit[k] = over
                    marked += over
            for c in range(dim):
                k0 = Kinv[i, 0, c]
                k1 = Kinv[i, 1, c]
                if three:
                    k2 = Kinv[i, 2, c]
                    H[i, 0, c] = m00 * k0 + m01 * k1 + m02 * k2
                    H[i, 1, c] = m10 * k0 + m11 * k1 + m12 * k2
                    H[i, 2, c] = m20 * k0 + m21 * k1 + m22 * k2
                else:
                    H[i, 0, c] = m00 * k0 + m01 * k1
                    H[i, 1, c] = m10 * k0 + m11 * k1
            M[i, 0, 0] = q00
            M[i, 0, 1] = q01
            M[i, 1, 0] = q10
            M[i, 1, 1] = q11
            if three:
                M[i, 0, 2] = q02
                M[i, 1, 2] = q12
                M[i, 2, 0] = q20
                M[i, 2, 1] = q21
                M[i, 2, 2] = q22
            if test and marked:
                row_hit[i] = 1
            total += marked
        return total

    return gradient


@nb.njit(cache=True, inline="always")
def _row3(T, i, a, three):
    """Row a of T[i] (N, dim, dim) as three scalars, 0 past dim (a < dim)."""
    return T[i, a, 0], T[i, a, 1], (T[i, a, 2] if three else 0.0)


@nb.njit(parallel=True, cache=True)
def stress_times_kinv(H, Kinv, lam, G, strain, C, alpha, A):
    """A_i = (P_i + P_hg,i) K_i^-1, in place: on entry ``A`` holds the hourglass moment M_i
    (from :func:`displacement_gradient`), on exit the stress term of the forces.
    P_i = P(I + H_i) is the elastic first Piola-Kirchhoff stress, P_hg,i = (alpha/2)(H_i C_i -
    M_i) the stress of the hourglass energy (module docstring). P itself is never stored (a
    state array less; outputs recompute stresses from H). Scalars only, zero-padded to 3 x 3
    in 2-D (the padding adds exact zeros, so 2-D sums are those of the 2 x 2 algebra).
    """
    n, dim = H.shape[0], H.shape[1]
    three = dim == 3
    svk = strain != STRAIN_LINEAR
    for i in nb.prange(n):
        h00, h01, h02 = _row3(H, i, 0, three)
        h10, h11, h12 = _row3(H, i, 1, three)
        h20, h21, h22 = _row3(H, i, 2, three) if three else (0.0, 0.0, 0.0)
        c00, c01, c02 = _row3(C, i, 0, three)
        c10, c11, c12 = _row3(C, i, 1, three)
        c20, c21, c22 = _row3(C, i, 2, three) if three else (0.0, 0.0, 0.0)
        m00, m01, m02 = _row3(A, i, 0, three)
        m10, m11, m12 = _row3(A, i, 1, three)
        m20, m21, m22 = _row3(A, i, 2, three) if three else (0.0, 0.0, 0.0)
        # P_hg = (alpha/2)(H C - M)
        ha = 0.5 * alpha
        g00 = ha * (-m00 + h00 * c00 + h01 * c10 + h02 * c20)
        g01 = ha * (-m01 + h00 * c01 + h01 * c11 + h02 * c21)
        g02 = ha * (-m02 + h00 * c02 + h01 * c12 + h02 * c22)
        g10 = ha * (-m10 + h10 * c00 + h11 * c10 + h12 * c20)
        g11 = ha * (-m11 + h10 * c01 + h11 * c11 + h12 * c21)
        g12 = ha * (-m12 + h10 * c02 + h11 * c12 + h12 * c22)
        g20 = ha * (-m20 + h20 * c00 + h21 * c10 + h22 * c20)
        g21 = ha * (-m21 + h20 * c01 + h21 * c11 + h22 * c21)
        g22 = ha * (-m22 + h20 * c02 + h21 * c12 + h22 * c22)
        # strain: linear sym(H), or Green (H + H^T + H^T H)/2 (symmetric: 6 entries)
        e00 = h00
        e11 = h11
        e22 = h22
        e01 = 0.5 * (h01 + h10)
        e02 = 0.5 * (h02 + h20)
        e12 = 0.5 * (h12 + h21)
        if svk:
            e00 += 0.5 * (h00 * h00 + h10 * h10 + h20 * h20)
            e11 += 0.5 * (h01 * h01 + h11 * h11 + h21 * h21)
            e22 += 0.5 * (h02 * h02 + h12 * h12 + h22 * h22)
            e01 += 0.5 * (h00 * h01 + h10 * h11 + h20 * h21)
            e02 += 0.5 * (h00 * h02 + h10 * h12 + h20 * h22)
            e12 += 0.5 * (h01 * h02 + h11 * h12 + h21 * h22)
        # S = 2 G E + lam tr(E) I (in 2-D E_zz = 0: the plane's tr)
        two_g = 2.0 * G[i]
        lt = lam[i] * (e00 + e11 + e22)
        s00 = two_g * e00 + lt
        s11 = two_g * e11 + lt
        s22 = (two_g * e22 + lt) if three else 0.0
        s01 = two_g * e01
        s02 = two_g * e02
        s12 = two_g * e12
        # P = F S = S + H S (svk) or sigma = S (linear); plus P_hg
        p00, p01, p02 = s00 + g00, s01 + g01, s02 + g02
        p10, p11, p12 = s01 + g10, s11 + g11, s12 + g12
        p20, p21, p22 = s02 + g20, s12 + g21, s22 + g22
        if svk:
            p00 += h00 * s00 + h01 * s01 + h02 * s02
            p01 += h00 * s01 + h01 * s11 + h02 * s12
            p02 += h00 * s02 + h01 * s12 + h02 * s22
            p10 += h10 * s00 + h11 * s01 + h12 * s02
            p11 += h10 * s01 + h11 * s11 + h12 * s12
            p12 += h10 * s02 + h11 * s12 + h12 * s22
            p20 += h20 * s00 + h21 * s01 + h22 * s02
            p21 += h20 * s01 + h21 * s11 + h22 * s12
            p22 += h20 * s02 + h21 * s12 + h22 * s22
        # A = (P + P_hg) K^-1
        k00, k01, k02 = _row3(Kinv, i, 0, three)
        k10, k11, k12 = _row3(Kinv, i, 1, three)
        k20, k21, k22 = _row3(Kinv, i, 2, three) if three else (0.0, 0.0, 0.0)
        A[i, 0, 0] = p00 * k00 + p01 * k10 + p02 * k20
        A[i, 0, 1] = p00 * k01 + p01 * k11 + p02 * k21
        A[i, 1, 0] = p10 * k00 + p11 * k10 + p12 * k20
        A[i, 1, 1] = p10 * k01 + p11 * k11 + p12 * k21
        if three:
            A[i, 0, 2] = p00 * k02 + p01 * k12 + p02 * k22
            A[i, 1, 2] = p10 * k02 + p11 * k12 + p12 * k22
            A[i, 2, 0] = p20 * k00 + p21 * k10 + p22 * k20
            A[i, 2, 1] = p20 * k01 + p21 * k11 + p22 * k21
            A[i, 2, 2] = p20 * k02 + p21 * k12 + p22 * k22


@nb.njit(parallel=True, cache=True)
def add_viscous_stress(H, Hdot, Kinv, lam, G, eta, A):
    """A_i += P_v,i K_i^-1 with the Kelvin–Voigt stress of the rate of deformation:
    l = Fdot F^-1 (F = I + H, Fdot = Hdot the kernel-corrected gradient of v [1/s]),
    D = sym(l), sigma_v = eta (lam tr(D) I + 2 G D) [Pa], P_v = J sigma_v F^-T = sigma_v cof(F);
    eta [s] (lagfsi.solid.model.SolidOptions.viscosity). Objective: a rigid rotation (l skew) has no
    stress, at any finite rotation. Scalars only (F is padded to 3 x 3 with F_zz = 1 in 2-D)."""
    n, dim = H.shape[0], H.shape[1]
    three = dim == 3
    for i in nb.prange(n):
        f00 = 1.0 + H[i, 0, 0]
        f01 = H[i, 0, 1]
        f10 = H[i, 1, 0]
        f11 = 1.0 + H[i, 1, 1]
        f02 = H[i, 0, 2] if three else 0.0
        f12 = H[i, 1, 2] if three else 0.0
        f20 = H[i, 2, 0] if three else 0.0
        f21 = H[i, 2, 1] if three else 0.0
        f22 = (1.0 + H[i, 2, 2]) if three else 1.0
        # cofactors c_ab (J F^-1 = cof^T, J F^-T = cof)
        c00 = f11 * f22 - f12 * f21
        c01 = f12 * f20 - f10 * f22
        c02 = f10 * f21 - f11 * f20
        c10 = f02 * f21 - f01 * f22
        c11 = f00 * f22 - f02 * f20
        c12 = f01 * f20 - f00 * f21
        c20 = f01 * f12 - f02 * f11
        c21 = f02 * f10 - f00 * f12
        c22 = f00 * f11 - f01 * f10
        inv_j = 1.0 / (f00 * c00 + f01 * c01 + f02 * c02)
        d0 = Hdot[i, 0, 0]
        d1 = Hdot[i, 0, 1]
        d3 = Hdot[i, 1, 0]
        d4 = Hdot[i, 1, 1]
        d2 = Hdot[i, 0, 2] if three else 0.0
        d5 = Hdot[i, 1, 2] if three else 0.0
        d6 = Hdot[i, 2, 0] if three else 0.0
        d7 = Hdot[i, 2, 1] if three else 0.0
        d8 = Hdot[i, 2, 2] if three else 0.0
        # l_ab = sum_k Fdot_ak cof_bk / J
        l00 = (d0 * c00 + d1 * c01 + d2 * c02) * inv_j
        l01 = (d0 * c10 + d1 * c11 + d2 * c12) * inv_j
        l02 = (d0 * c20 + d1 * c21 + d2 * c22) * inv_j
        l10 = (d3 * c00 + d4 * c01 + d5 * c02) * inv_j
        l11 = (d3 * c10 + d4 * c11 + d5 * c12) * inv_j
        l12 = (d3 * c20 + d4 * c21 + d5 * c22) * inv_j
        l20 = (d6 * c00 + d7 * c01 + d8 * c02) * inv_j
        l21 = (d6 * c10 + d7 * c11 + d8 * c12) * inv_j
        l22 = (d6 * c20 + d7 * c21 + d8 * c22) * inv_j
        tr = l00 + l11 + (l22 if three else 0.0)
        g, lt = G[i], lam[i] * tr
        s00 = eta * (2.0 * g * l00 + lt)
        s11 = eta * (2.0 * g * l11 + lt)
        s22 = eta * (2.0 * g * l22 + lt)
        s01 = eta * g * (l01 + l10)
        s02 = eta * g * (l02 + l20)
        s12 = eta * g * (l12 + l21)
        # P_v = sigma cof, row by row; then A += P_v K^-1
        for a in range(dim):
            if a == 0:
                r0, r1, r2 = s00, s01, s02
            elif a == 1:
                r0, r1, r2 = s01, s11, s12
            else:
                r0, r1, r2 = s02, s12, s22
            if not three:
                r2 = 0.0
            p0 = r0 * c00 + r1 * c10 + r2 * c20
            p1 = r0 * c01 + r1 * c11 + r2 * c21
            p2 = r0 * c02 + r1 * c12 + r2 * c22
            for k in range(dim):
                acc = p0 * Kinv[i, 0, k] + p1 * Kinv[i, 1, k]
                if three:
                    acc += p2 * Kinv[i, 2, k]
                A[i, a, k] += acc


def correspondence_forces(
    X, u, volume, offsets, indices, wtab, wcls, H, A, E, alpha, f, own=None
) -> None:
    """Internal force f_i [N] (N, dim): -dW/dx_i of the elastic plus hourglass energy.

    Per bond: t = V_i V_j w (A_i + A_j) X_ij, and the direct hourglass term
    -(alpha/2) c_ij (e_i + e_j), e = H X_ij - u_ij of each end, c_ij = V_i V_j w E_ij/|X_ij|^2;
    together f_ij = [V_i V_j w (A_i + A_j) + hg (H_i + H_j)] X_ij - 2 hg u_ij with
    hg = -(alpha/2) c_ij: one matrix-vector product per bond instead of four.

    ``own`` (N,), 1 or 0: whether a particle's own energy counts (0: a ghost of a condition at
    a face, whose A must then be 0 too); its hourglass terms e_i are weighted by it.
    """
    kernel = _forces_kernel(X.shape[1], own is not None)
    kernel(X, u, volume, offsets, indices, wtab, wcls, H, A, E, alpha,
           np.ones(0) if own is None else own, f)  # fmt: skip


@functools.cache
def _forces_kernel(dim: int, weighted: bool):
    """:func:`correspondence_forces` compiled for ``dim``, row i's values loaded once per row;
    ``weighted``: with the own-energy weights (else they are 1, folded away at compile time)."""
    three = dim == 3

    @nb.njit(parallel=True, cache=True, fastmath=set(FAST))
    def forces(X, u, volume, offsets, indices, wtab, wcls, H, A, E, alpha, own, f):
        for i in nb.prange(X.shape[0]):
            xi0, xi1, xi2 = X[i, 0], X[i, 1], (X[i, 2] if three else 0.0)
            ui0, ui1, ui2 = u[i, 0], u[i, 1], (u[i, 2] if three else 0.0)
            a00, a01, a02 = _row3(A, i, 0, three)
            a10, a11, a12 = _row3(A, i, 1, three)
            h00, h01, h02 = _row3(H, i, 0, three)
            h10, h11, h12 = _row3(H, i, 1, three)
            a20 = a21 = a22 = h20 = h21 = h22 = 0.0
            if three:
                a20, a21, a22 = _row3(A, i, 2, three)
                h20, h21, h22 = _row3(H, i, 2, three)
            vi = volume[i]
            ei = E[i]
            wi = own[i] if weighted else 1.0
            f0 = f1 = f2 = 0.0
            for k in range(offsets[i], offsets[i + 1]):
                j = indices[k]
                X0 = X[j, 0] - xi0
                X1 = X[j, 1] - xi1
                X2 = X[j, 2] - xi2 if three else 0.0
                vvw = vi * volume[j] * wtab[wcls[k]]
                hg = -0.25 * alpha * vvw * (ei + E[j]) / (X0 * X0 + X1 * X1 + X2 * X2)
                wj = own[j] if weighted else 1.0
                c00 = vvw * (a00 + A[j, 0, 0]) + hg * (wi * h00 + wj * H[j, 0, 0])
                c01 = vvw * (a01 + A[j, 0, 1]) + hg * (wi * h01 + wj * H[j, 0, 1])
                c10 = vvw * (a10 + A[j, 1, 0]) + hg * (wi * h10 + wj * H[j, 1, 0])
                c11 = vvw * (a11 + A[j, 1, 1]) + hg * (wi * h11 + wj * H[j, 1, 1])
                f0 += c00 * X0 + c01 * X1 - (wi + wj) * hg * (u[j, 0] - ui0)
                f1 += c10 * X0 + c11 * X1 - (wi + wj) * hg * (u[j, 1] - ui1)
                if three:
                    c02 = vvw * (a02 + A[j, 0, 2]) + hg * (wi * h02 + wj * H[j, 0, 2])
                    c12 = vvw * (a12 + A[j, 1, 2]) + hg * (wi * h12 + wj * H[j, 1, 2])
                    c20 = vvw * (a20 + A[j, 2, 0]) + hg * (wi * h20 + wj * H[j, 2, 0])
                    c21 = vvw * (a21 + A[j, 2, 1]) + hg * (wi * h21 + wj * H[j, 2, 1])
                    c22 = vvw * (a22 + A[j, 2, 2]) + hg * (wi * h22 + wj * H[j, 2, 2])
                    f0 += c02 * X2
                    f1 += c12 * X2
                    f2 += c20 * X0 + c21 * X1 + c22 * X2 - (wi + wj) * hg * (u[j, 2] - ui2)
            f[i, 0] = f0
            f[i, 1] = f1
            if three:
                f[i, 2] = f2

    return forces
