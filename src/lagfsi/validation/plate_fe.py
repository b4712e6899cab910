"""An independent reference for the 2-D Hertz indentation of a *finite* plate: linear finite
elements (plane strain, bilinear quadrilaterals, 2 x 2 Gauss points) on a graded grid.

Why: the 2-D indentation d = (2P/(pi E*)) [ln(2h/a) - nu/(2(1-nu))] (docs/validation.md §3) is the
approach between the indenter and the point at depth h on the axis of a *half-plane*. A plate
of depth h on a fixed base with free sides is a different elastic problem; for h = 10a its d is
about 7-8 % larger (this module, and the particle model agree). So the Hertz case reports d
against both: the formula, and this solution of the same plate under the Hertz pressure
p(x) = p0 sqrt(1 - x^2/a^2). Nothing here uses lagfsi's particle method.

The grid is uniform (spacing ``h0``) out to 1.5 a from the load and grows geometrically (factor
1.08) beyond; at h0 = a/20 the indentation is converged to 0.03 % (a/20 against a/40). Over a
domain of 400 a it reproduces the formula's half-plane approach to 0.4 %
(tests/test_hertz.py).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spl

Array = np.ndarray


def graded(length: float, h0: float, uniform: float, growth: float = 1.08) -> Array:
    """Grid coordinates from 0 to ``length`` [m]: spacing h0 up to ``uniform``, then growing."""
    xs = [0.0]
    h = h0
    while xs[-1] < length * (1 - 1e-12):
        if xs[-1] >= uniform:
            h *= growth
        xs.append(min(length, xs[-1] + h))
    return np.array(xs)


def element_stiffness(hx: Array, hy: Array, D: Array) -> Array:
    """(n_el, 8, 8) stiffness of rectangular bilinear elements of sides hx, hy (n_el,) [m]
    (2 x 2 Gauss points), D the (3, 3) plane elasticity matrix [Pa]; nodes counter-clockwise
    from the lower left, dofs (u_x, u_y) per node."""
    Ke = np.zeros((hx.shape[0], 8, 8))
    g = 1 / np.sqrt(3)
    for xi in (-g, g):
        for eta in (-g, g):
            dxi = 0.25 * np.array([-(1 - eta), 1 - eta, 1 + eta, -(1 + eta)])
            deta = 0.25 * np.array([-(1 - xi), -(1 + xi), 1 + xi, 1 - xi])
            dNx = dxi[None, :] * 2 / hx[:, None]
            dNy = deta[None, :] * 2 / hy[:, None]
            B = np.zeros((hx.shape[0], 3, 8))
            B[:, 0, 0::2] = dNx
            B[:, 1, 1::2] = dNy
            B[:, 2, 0::2] = dNy
            B[:, 2, 1::2] = dNx
            Ke += np.einsum("eki,kl,elj->eij", B, D, B) * (hx * hy / 4)[:, None, None]
    return Ke


def plate_displacement(
    half_width: float, depth: float, a: float, p0: float, E: float, nu: float, h0: float
) -> tuple[Array, Array, Array]:
    """Solve the plate [-W, W] x [-depth, 0] [m], base fixed, sides free, Hertz pressure
    p0 sqrt(1 - x^2/a^2) [Pa] on the top. Returns (x grid (nx,), y grid (ny,), u (nx, ny, 2) [m])."""
    xp = graded(half_width, h0, 1.5 * a)
    x = np.concatenate([-xp[::-1], xp[1:]])
    y = -graded(depth, h0, 1.5 * a)[::-1]
    nx, ny = x.size, y.size
    nid = np.arange(nx * ny).reshape(nx, ny)
    lam = E * nu / ((1 + nu) * (1 - 2 * nu))
    G = E / (2 * (1 + nu))
    D = np.array([[lam + 2 * G, lam, 0], [lam, lam + 2 * G, 0], [0, 0, G]])
    el = np.stack([nid[:-1, :-1], nid[1:, :-1], nid[1:, 1:], nid[:-1, 1:]], -1).reshape(-1, 4)
    hx = np.repeat(np.diff(x), ny - 1)
    hy = np.tile(np.diff(y), nx - 1)
    Ke = element_stiffness(hx, hy, D)
    dofs = np.stack([2 * el, 2 * el + 1], -1).reshape(-1, 8)
    rows = np.repeat(dofs, 8, axis=1).ravel()
    cols = np.tile(dofs, (1, 8)).ravel()
    K = sp.coo_matrix((Ke.ravel(), (rows, cols)), shape=(2 * nx * ny,) * 2).tocsr()
    f = np.zeros(2 * nx * ny)
    top = nid[:, -1]
    s = (np.arange(40) + 0.5) / 40  # 40-point midpoint rule per edge: consistent nodal loads
    for k in np.flatnonzero(np.abs(x[:-1]) < a):
        xs = x[k] + (x[k + 1] - x[k]) * s
        p = p0 * np.sqrt(np.clip(1 - xs**2 / a**2, 0, None)) * (x[k + 1] - x[k]) / 40
        f[2 * top[k] + 1] -= np.sum(p * (1 - s))
        f[2 * top[k + 1] + 1] -= np.sum(p * s)
    fixed = np.concatenate([2 * nid[:, 0], 2 * nid[:, 0] + 1])
    free = np.setdiff1d(np.arange(2 * nx * ny), fixed)
    u = np.zeros(2 * nx * ny)
    u[free] = spl.spsolve(K[free][:, free].tocsc(), f[free])
    return x, y, u.reshape(nx, ny, 2)


def plate_indentation(
    half_width: float, depth: float, a: float, p0: float, E: float, nu: float, h0: float
) -> float:
    """Indentation d [m] of the plate under the Hertz pressure: -u_y at the top centre."""
    x, _, u = plate_displacement(half_width, depth, a, p0, E, nu, h0)
    return float(-u[int(np.argmin(np.abs(x))), -1, 1])
