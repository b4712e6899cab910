"""Pair geometry of particles in an open or periodic box, as the pair loops use it.

``separation`` is x_i - x_j to the nearest periodic image (minimum image; Allen & Tildesley,
*Computer Simulation of Liquids*, §1.5), taken as three scalars so that a 2-D loop carries a
constant zero third coordinate. Positions in m; a period of 0 means the axis is not periodic.
"""

from __future__ import annotations

import numba as nb
import numpy as np


@nb.njit(cache=True, inline="always")
def separation(xi0, xi1, xi2, x, j, p0, p1, p2, dim):
    """x_i - x_j [m] as three scalars (the third 0 in 2-D), to the nearest periodic image.

    x_i and the periods (p0, p1, p2; 0 = not periodic) come in as scalars that the caller loads
    once per row: loads from arrays inside the pair loop are not hoisted (they may alias the
    output arrays), and they cost about a third of a light pair loop.
    """
    d0 = xi0 - x[j, 0]
    if p0 > 0.0:
        d0 -= p0 * np.rint(d0 / p0)
    d1 = xi1 - x[j, 1]
    if p1 > 0.0:
        d1 -= p1 * np.rint(d1 / p1)
    d2 = 0.0
    if dim == 3:
        d2 = xi2 - x[j, 2]
        if p2 > 0.0:
            d2 -= p2 * np.rint(d2 / p2)
    return d0, d1, d2


@nb.njit(cache=True, inline="always")
def row_point(x, i, dim):
    """x_i as three scalars (the third 0 in 2-D)."""
    return x[i, 0], x[i, 1], (x[i, 2] if dim == 3 else 0.0)


@nb.njit(cache=True, inline="always")
def periods(period, dim):
    """The periods as three scalars (0 = not periodic)."""
    return period[0], period[1], (period[2] if dim == 3 else 0.0)
