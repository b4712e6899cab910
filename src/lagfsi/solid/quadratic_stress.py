"""The order-2 stress kernels written in scalars: Z_i = T_i M_i^-1 - (alpha/2) Eh_i D_i.

The same sums as the generic kernel of :mod:`lagfsi.solid.quadratic` (whose small matrices live
in scratch arrays, which numba keeps in memory): T = d psi / d D (dim, nq) is the first
Piola-Kirchhoff stress P in the first dim columns plus the cube correction's terms, the
hyperstress (s^2/12) Pi_a in the columns of the second gradient,

    psi = psi(E) + (s^2/12) sum_a psi(E'_a),   T[:, :dim] = P + (s^2/12) sum_a G_a S'_a  (svk),
    Pi_a = F S'_a (svk) or S'_a (linear),      T[k, col(a, b)] += (s^2/12) Pi_a[k, b],

S = lam tr(E) I + 2 G E, S'_a that of E'_a (module docstring of :mod:`lagfsi.solid.quadratic`).
Every 3x3 matrix is a 9-tuple in row-major order, every symmetric one a 6-tuple
(00, 11, 22, 01, 02, 12); the 2-D kernel works in named scalars. Column order of D and Z:
2-D (x, y, xx, yy, xy), 3-D (x, y, z, xx, yy, zz, xy, xz, yz). Stresses in Pa.
"""

from __future__ import annotations

import functools

import numba as nb

from .correspondence import FAST


@nb.njit(cache=True, inline="always")
def _pk2_2(e00, e11, e01, lam, g):
    """2-D S = lam tr(E) I + 2 G E as (S00, S11, S01), and psi = S:E / 2 [Pa]."""
    lt = lam * (e00 + e11)
    s00, s11, s01 = 2.0 * g * e00 + lt, 2.0 * g * e11 + lt, 2.0 * g * e01
    return s00, s11, s01, 0.5 * (s00 * e00 + s11 * e11) + s01 * e01


@functools.cache
def plane_stress_kernel(svk: bool):
    """The 2-D kernel: Z (N, 2, 5) from D (N, 2, 5), Minv (N, 5, 5) and the material."""

    @nb.njit(parallel=True, cache=True, fastmath=set(FAST))
    def stress2(D, Minv, lam, G, size, alpha, Eh, Pextra, Z):
        viscous = Pextra.shape[0] > 0
        for i in nb.prange(D.shape[0]):
            if Eh[i] == 0.0:
                Z[i] = 0.0
                continue
            la, g, c = lam[i], G[i], size[i] ** 2 / 12.0
            h00, h01, h10, h11 = D[i, 0, 0], D[i, 0, 1], D[i, 1, 0], D[i, 1, 1]
            f00, f01, f10, f11 = 1.0 + h00, h01, h10, 1.0 + h11
            if svk:
                e00 = 0.5 * (f00 * f00 + f10 * f10 - 1.0)
                e11 = 0.5 * (f01 * f01 + f11 * f11 - 1.0)
                e01 = 0.5 * (f00 * f01 + f10 * f11)
            else:
                e00, e11, e01 = h00, h11, 0.5 * (h01 + h10)
            s00, s11, s01, _ = _pk2_2(e00, e11, e01, la, g)
            if svk:  # P = F S
                t00, t01 = f00 * s00 + f01 * s01, f00 * s01 + f01 * s11
                t10, t11 = f10 * s00 + f11 * s01, f10 * s01 + f11 * s11
            else:
                t00, t01, t10, t11 = s00, s01, s01, s11
            if viscous:
                t00 += Pextra[i, 0, 0]
                t01 += Pextra[i, 0, 1]
                t10 += Pextra[i, 1, 0]
                t11 += Pextra[i, 1, 1]
            # the cube's correction, a = x then y: G_a = [[g00, g01], [g10, g11]], G_a[k, b] = u_k,ab
            t02 = t03 = t04 = t12 = t13 = t14 = 0.0
            for a in range(2):
                if a == 0:  # G_x: (u_k,xx, u_k,xy)
                    g00, g01, g10, g11 = D[i, 0, 2], D[i, 0, 4], D[i, 1, 2], D[i, 1, 4]
                else:  # G_y: (u_k,xy, u_k,yy)
                    g00, g01, g10, g11 = D[i, 0, 4], D[i, 0, 3], D[i, 1, 4], D[i, 1, 3]
                if svk:  # E'_a = sym(F^T G_a)
                    q00 = f00 * g00 + f10 * g10
                    q11 = f01 * g01 + f11 * g11
                    q01 = 0.5 * (f00 * g01 + f10 * g11 + f01 * g00 + f11 * g10)
                else:
                    q00, q11, q01 = g00, g11, 0.5 * (g01 + g10)
                r00, r11, r01, _ = _pk2_2(q00, q11, q01, la, g)
                if svk:  # Pi_a = c F S'; d psi_c / dF = c G_a S'
                    p00, p01 = c * (f00 * r00 + f01 * r01), c * (f00 * r01 + f01 * r11)
                    p10, p11 = c * (f10 * r00 + f11 * r01), c * (f10 * r01 + f11 * r11)
                    t00 += c * (g00 * r00 + g01 * r01)
                    t01 += c * (g00 * r01 + g01 * r11)
                    t10 += c * (g10 * r00 + g11 * r01)
                    t11 += c * (g10 * r01 + g11 * r11)
                else:
                    p00, p01, p10, p11 = c * r00, c * r01, c * r01, c * r11
                if a == 0:  # Pi_x[:, x] -> column xx, Pi_x[:, y] -> column xy
                    t02 += p00
                    t12 += p10
                    t04 += p01
                    t14 += p11
                else:  # Pi_y[:, x] -> column xy, Pi_y[:, y] -> column yy
                    t04 += p00
                    t14 += p10
                    t03 += p01
                    t13 += p11
            ha = 0.5 * alpha * Eh[i]
            for b in range(5):
                m0, m1, m2, m3, m4 = (Minv[i, 0, b], Minv[i, 1, b], Minv[i, 2, b],
                                      Minv[i, 3, b], Minv[i, 4, b])  # fmt: skip
                Z[i, 0, b] = (t00 * m0 + t01 * m1 + t02 * m2 + t03 * m3 + t04 * m4
                              - ha * D[i, 0, b])  # fmt: skip
                Z[i, 1, b] = (t10 * m0 + t11 * m1 + t12 * m2 + t13 * m3 + t14 * m4
                              - ha * D[i, 1, b])  # fmt: skip

    return stress2


@nb.njit(cache=True, inline="always")
def _sym_atb(A, B):
    """sym(A^T B) of two 3x3 matrices (9-tuples) as a 6-tuple."""
    c00 = A[0] * B[0] + A[3] * B[3] + A[6] * B[6]
    c11 = A[1] * B[1] + A[4] * B[4] + A[7] * B[7]
    c22 = A[2] * B[2] + A[5] * B[5] + A[8] * B[8]
    c01 = A[0] * B[1] + A[3] * B[4] + A[6] * B[7]
    c10 = A[1] * B[0] + A[4] * B[3] + A[7] * B[6]
    c02 = A[0] * B[2] + A[3] * B[5] + A[6] * B[8]
    c20 = A[2] * B[0] + A[5] * B[3] + A[8] * B[6]
    c12 = A[1] * B[2] + A[4] * B[5] + A[7] * B[8]
    c21 = A[2] * B[1] + A[5] * B[4] + A[8] * B[7]
    return (c00, c11, c22, 0.5 * (c01 + c10), 0.5 * (c02 + c20), 0.5 * (c12 + c21))


@nb.njit(cache=True, inline="always")
def _sym(A):
    """sym(A) of a 3x3 matrix (9-tuple) as a 6-tuple."""
    return (A[0], A[4], A[8], 0.5 * (A[1] + A[3]), 0.5 * (A[2] + A[6]), 0.5 * (A[5] + A[7]))


@nb.njit(cache=True, inline="always")
def _pk2_3(e, lam, g):
    """3-D S = lam tr(E) I + 2 G E [Pa] of a symmetric E (6-tuple) as a 6-tuple."""
    lt = lam * (e[0] + e[1] + e[2])
    g2 = 2.0 * g
    return (g2 * e[0] + lt, g2 * e[1] + lt, g2 * e[2] + lt, g2 * e[3], g2 * e[4], g2 * e[5])


@nb.njit(cache=True, inline="always")
def _mul_sym(A, s):
    """A S of a 3x3 matrix (9-tuple) and a symmetric one (6-tuple) as a 9-tuple."""
    return (A[0] * s[0] + A[1] * s[3] + A[2] * s[4], A[0] * s[3] + A[1] * s[1] + A[2] * s[5],
            A[0] * s[4] + A[1] * s[5] + A[2] * s[2], A[3] * s[0] + A[4] * s[3] + A[5] * s[4],
            A[3] * s[3] + A[4] * s[1] + A[5] * s[5], A[3] * s[4] + A[4] * s[5] + A[5] * s[2],
            A[6] * s[0] + A[7] * s[3] + A[8] * s[4], A[6] * s[3] + A[7] * s[1] + A[8] * s[5],
            A[6] * s[4] + A[7] * s[5] + A[8] * s[2])  # fmt: skip


@nb.njit(cache=True, inline="always")
def _full(s):
    """A symmetric 3x3 matrix (6-tuple) as a 9-tuple."""
    return (s[0], s[3], s[4], s[3], s[1], s[5], s[4], s[5], s[2])


@nb.njit(cache=True, inline="always")
def _add(A, B, c):
    """A + c B of two 9-tuples."""
    return (A[0] + c * B[0], A[1] + c * B[1], A[2] + c * B[2], A[3] + c * B[3], A[4] + c * B[4],
            A[5] + c * B[5], A[6] + c * B[6], A[7] + c * B[7], A[8] + c * B[8])  # fmt: skip


@nb.njit(cache=True, inline="always")
def _second(D, i, c0, c1, c2):
    """G_a (9-tuple), G_a[k, b] = u_k,ab, from the columns (c0, c1, c2) of D_i holding u_k,a."""
    return (D[i, 0, c0], D[i, 0, c1], D[i, 0, c2], D[i, 1, c0], D[i, 1, c1], D[i, 1, c2],
            D[i, 2, c0], D[i, 2, c1], D[i, 2, c2])  # fmt: skip


@functools.cache
def solid_stress_kernel(svk: bool):
    """The 3-D kernel: Z (N, 3, 9) from D (N, 3, 9), Minv (N, 9, 9) and the material."""

    @nb.njit(parallel=True, cache=True, fastmath=set(FAST))
    def stress3(D, Minv, lam, G, size, alpha, Eh, Pextra, Z):
        viscous = Pextra.shape[0] > 0
        eye = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
        for i in nb.prange(D.shape[0]):
            if Eh[i] == 0.0:
                Z[i] = 0.0
                continue
            la, g, c = lam[i], G[i], size[i] ** 2 / 12.0
            H = (D[i, 0, 0], D[i, 0, 1], D[i, 0, 2], D[i, 1, 0], D[i, 1, 1], D[i, 1, 2],
                 D[i, 2, 0], D[i, 2, 1], D[i, 2, 2])  # fmt: skip
            F = _add(eye, H, 1.0)
            E = _sym(H)
            if svk:  # E = sym(H) + H^T H / 2, without F^T F - I's cancellation at small strain
                C = _sym_atb(H, H)
                E = (E[0] + 0.5 * C[0], E[1] + 0.5 * C[1], E[2] + 0.5 * C[2],
                     E[3] + 0.5 * C[3], E[4] + 0.5 * C[4], E[5] + 0.5 * C[5])  # fmt: skip
            S = _pk2_3(E, la, g)
            P = _mul_sym(F, S) if svk else _full(S)
            if viscous:
                P = (P[0] + Pextra[i, 0, 0], P[1] + Pextra[i, 0, 1], P[2] + Pextra[i, 0, 2],
                     P[3] + Pextra[i, 1, 0], P[4] + Pextra[i, 1, 1], P[5] + Pextra[i, 1, 2],
                     P[6] + Pextra[i, 2, 0], P[7] + Pextra[i, 2, 1], P[8] + Pextra[i, 2, 2])  # fmt: skip
            # the cube's correction: Pi_a = F S'_a (svk) or S'_a, and c G_a S'_a on P (svk)
            G0 = _second(D, i, 3, 6, 7)  # u_k,xb
            G1 = _second(D, i, 6, 4, 8)  # u_k,yb
            G2 = _second(D, i, 7, 8, 5)  # u_k,zb
            S0 = _pk2_3(_sym_atb(F, G0) if svk else _sym(G0), la, g)
            S1 = _pk2_3(_sym_atb(F, G1) if svk else _sym(G1), la, g)
            S2 = _pk2_3(_sym_atb(F, G2) if svk else _sym(G2), la, g)
            if svk:
                P = _add(_add(_add(P, _mul_sym(G0, S0), c), _mul_sym(G1, S1), c),
                         _mul_sym(G2, S2), c)  # fmt: skip
                Q0, Q1, Q2 = _mul_sym(F, S0), _mul_sym(F, S1), _mul_sym(F, S2)
            else:
                Q0, Q1, Q2 = _full(S0), _full(S1), _full(S2)
            ha = 0.5 * alpha * Eh[i]
            for x in range(3):
                r = 3 * x
                T = (P[r], P[r + 1], P[r + 2], c * Q0[r], c * Q1[r + 1], c * Q2[r + 2],
                     c * (Q0[r + 1] + Q1[r]), c * (Q0[r + 2] + Q2[r]),
                     c * (Q1[r + 2] + Q2[r + 1]))  # fmt: skip
                for b in range(9):
                    z = -ha * D[i, x, b]
                    for q in range(9):
                        z += T[q] * Minv[i, q, b]
                    Z[i, x, b] = z

    return stress3
