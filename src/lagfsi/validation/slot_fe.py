"""An independent reference for Sneddon's pressurised crack as the particle model builds it:
a *finite* plate with a central *slot* (a crack of height 2b, since the water needs room),
pressure p on the slot's faces, by linear finite elements (plane strain, bilinear
quadrilaterals, 2 x 2 Gauss points). Nothing here uses lagfsi's particle method.

Why: Sneddon's opening w(x) = 4 (1 - nu^2) p / E sqrt(a^2 - x^2) is that of a slit (b = 0)
in an infinite plate. The validation's plate is W = 10 a wide and its slot three particles
high, and both move the opening by a few per cent; this solution of the same geometry says by
how much, so that the particle model is judged against the problem it solves as well as
against the formula.

By symmetry a quarter is solved: [0, W/2] x [0, H/2] less the slot's quarter [0, a] x [0, b];
u_x = 0 on x = 0, u_y = 0 on y = 0 ahead of the slot (x > a); the slot's top face (y = b) and
end (x = a) carry the pressure, the outer edges are free. The grid is uniform (spacing
``h0``, a and b on grid lines) out to 1.5 a and grows geometrically (1.08) beyond.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spl

from .plate_fe import element_stiffness, graded

Array = np.ndarray


def slot_plate(
    half_width: float, half_height: float, a: float, b: float, p: float, E: float, nu: float,
    h0: float,
) -> tuple[Array, Array, Array]:  # fmt: skip
    """Solve the quarter plate (module docstring): half-width and half-height [m], the slot's
    half-length ``a`` and half-height ``b`` [m] (b = 0: a slit), pressure ``p`` [Pa], E [Pa],
    nu, grid spacing ``h0`` [m] (a / h0 and b / h0 whole numbers). Returns (x (nx,), y (ny,),
    u (nx, ny, 2) [m]; nodes inside the slot hold zeros)."""
    for name, v in (("a", a), ("b", b)):
        if abs(v / h0 - round(v / h0)) > 1e-9:
            raise ValueError(f"{name} / h0 = {v / h0} must be a whole number")
    x = graded(half_width, h0, 1.5 * a)
    y = graded(half_height, h0, 1.5 * a)
    nx, ny = x.size, y.size
    nid = np.arange(nx * ny).reshape(nx, ny)
    lam = E * nu / ((1 + nu) * (1 - 2 * nu))
    G = E / (2 * (1 + nu))
    D = np.array([[lam + 2 * G, lam, 0], [lam, lam + 2 * G, 0], [0, 0, G]])
    ia, jb = int(np.argmin(np.abs(x - a))), int(np.argmin(np.abs(y - b)))
    ex, ey = np.meshgrid(np.arange(nx - 1), np.arange(ny - 1), indexing="ij")
    keep = ~((ex < ia) & (ey < jb))  # the slot's quarter is empty
    ex, ey = ex[keep], ey[keep]
    el = np.stack([nid[ex, ey], nid[ex + 1, ey], nid[ex + 1, ey + 1], nid[ex, ey + 1]], -1)
    Ke = element_stiffness(np.diff(x)[ex], np.diff(y)[ey], D)
    dofs = np.stack([2 * el, 2 * el + 1], -1).reshape(-1, 8)
    rows = np.repeat(dofs, 8, axis=1).ravel()
    cols = np.tile(dofs, (1, 8)).ravel()
    n = 2 * nx * ny
    K = sp.coo_matrix((Ke.ravel(), (rows, cols)), shape=(n, n)).tocsr()
    f = np.zeros(n)
    # the pressure pushes the material away from the slot: +y on its top face y = b, 0 <= x <= a
    for k in range(ia):
        half = 0.5 * p * (x[k + 1] - x[k])
        f[2 * nid[k, jb] + 1] += half
        f[2 * nid[k + 1, jb] + 1] += half
    for k in range(jb):  # +x on its end x = a, 0 <= y <= b
        half = 0.5 * p * (y[k + 1] - y[k])
        f[2 * nid[ia, k]] += half
        f[2 * nid[ia, k + 1]] += half
    used = np.zeros(n, bool)
    used[dofs.ravel()] = True
    fixed = np.zeros(n, bool)
    fixed[2 * nid[0, :]] = True  # symmetry x = 0
    fixed[2 * nid[ia:, 0] + 1] = True  # symmetry y = 0 ahead of the slot
    free = np.flatnonzero(used & ~fixed)
    u = np.zeros(n)
    u[free] = spl.spsolve(K[free][:, free].tocsc(), f[free])
    return x, y, u.reshape(nx, ny, 2)


def slot_opening(
    x_at: Array, y_at: float, half_width: float, half_height: float, a: float, b: float,
    p: float, E: float, nu: float, h0: float,
) -> Array:  # fmt: skip
    """The opening 2 u_y [m] between the points (x, +y_at) and (x, -y_at) for each x of
    ``x_at`` (|x| < a, y_at >= b, on or above the slot's face), by linear interpolation."""
    x, y, u = slot_plate(half_width, half_height, a, b, p, E, nu, h0)
    j = int(np.searchsorted(y, y_at, side="right") - 1)
    t = (y_at - y[j]) / (y[j + 1] - y[j])
    uy = (1 - t) * u[:, j, 1] + t * u[:, j + 1, 1]
    return 2.0 * np.interp(np.abs(np.asarray(x_at, float)), x, uy)
