"""Neighbour search: a cell-linked list giving CSR neighbour arrays, O(N); a brute-force oracle.

The CSR pair ``(offsets, indices)`` lists, for particle i, its neighbours
``indices[offsets[i]:offsets[i+1]]`` (int32, sorted ascending, i itself excluded): every j with
``|x_j - x_i| < radius``. Both passes are gather loops (each particle fills only its own row),
so the result is the same whatever the thread count. Reference: Hockney & Eastwood,
*Computer Simulation Using Particles* (1988), §8-4 (chaining mesh).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..errors import InputError, SimulationError

Array = np.ndarray

#: A cell grid of more than this many cells per particle is checked for a flown-away particle.
MAX_CELLS_PER_PARTICLE = 64
#: The largest sparse grid accepted when no particle is far out (a thin ring, a long pipe):
#: 2^24 cells, 128 MB of cell starts.
MAX_SPARSE_CELLS = 2**24


def _check_grid(x: Array, shape: Array, cell: float) -> None:
    """Refuse a cell grid made huge by a particle that has left the domain.

    A grid of more than 64 cells per particle is either a sparse body (a thin ring of radius
    R/dx has ~2 pi R/dx particles in ~(2R/dx)^2 cells) or a few particles far from the rest. Tell
    them apart by the grid of the central 99.8 % of the particles along each axis: if that is
    as large (within 4x) and the whole grid is under MAX_SPARSE_CELLS, the body is just sparse.
    """
    n = x.shape[0]
    cells = float(np.prod(shape.astype(float)))  # (3,) cells per axis, as floats
    if cells <= MAX_CELLS_PER_PARTICLE * n + 4096:
        return
    if n >= 1000 and cells <= MAX_SPARSE_CELLS:
        lo, hi = np.quantile(x, [0.001, 0.999], axis=0)
        core = float(np.prod(np.floor((hi - lo) / cell) + 1))
        if cells <= 4.0 * core:
            return
    far = int(np.argmax(np.sum((x - np.median(x, axis=0)) ** 2, axis=1)))
    span = x.max(axis=0) - x.min(axis=0)
    raise SimulationError(
        f"neighbour search: particles span {span} m ({shape.tolist()} cells of {cell} m for "
        f"{n} particles); particle {far} at {x[far].tolist()} has most likely left the domain"
    )


def _cell_grid(x: Array, cell: float) -> tuple[Array, Array, Array]:
    """The grid over points ``x`` (N, dim): lower corner (3,) [m], cell sizes (3,) [m] and shape
    (3,); the third axis is a single cell in 2-D. Cells are found on the fly by
    :func:`_cell_of` (no (N, 3) array of cell coordinates: the search's memory peak)."""
    if not np.all(np.isfinite(x)):
        bad = int(np.flatnonzero(~np.all(np.isfinite(x), axis=1))[0])
        raise SimulationError(
            f"neighbour search: particle {bad} has a non-finite position {x[bad]}"
        )
    dim = x.shape[1]
    lo = np.zeros(3)
    lo[:dim] = x.min(axis=0)
    span = x.max(axis=0) - lo[:dim]
    shape = np.ones(3)
    shape[:dim] = np.floor(span / cell) + 1.0
    _check_grid(x, shape, cell)  # in floats: a particle flung far away overflows no integer
    return lo, np.full(3, float(cell)), shape.astype(np.int64)


@nb.njit(cache=True, inline="always")
def _cell_of(x, i, lo, cell, shape):
    """Cell coordinates (3 ints) of particle i: floor((x - lo) / cell), the last cell holding
    the points on the grid's upper edge; 0 along axes past x's dimension."""
    # the third as one conditional expression: assigned in an if-block instead, it made the
    # inlined function ~20x slower (numba 0.61-0.68)
    c0 = min(int(math.floor((x[i, 0] - lo[0]) / cell[0])), shape[0] - 1)
    c1 = min(int(math.floor((x[i, 1] - lo[1]) / cell[1])), shape[1] - 1)
    c2 = min(int(math.floor((x[i, 2] - lo[2]) / cell[2])), shape[2] - 1) if x.shape[1] == 3 else 0
    return c0, c1, c2


@nb.njit(cache=True)
def _bin(x: Array, lo: Array, cell: Array, shape: Array) -> tuple[Array, Array]:
    """Counting sort of particles by linear cell id: (order (N,) int32, cell_start (ncell+1,)).

    The cell id is computed twice (count, then place) rather than stored, and the cells are
    filled from their ends down, in ``start`` itself: no array but the two returned (a sparse
    grid's cell array can outweigh the particles').
    """
    n = x.shape[0]
    s0, s1, s2 = shape[0], shape[1], shape[2]
    ncell = s0 * s1 * s2
    start = np.zeros(ncell + 1, np.int64)
    for i in range(n):
        c0, c1, c2 = _cell_of(x, i, lo, cell, shape)
        start[(c0 * s1 + c1) * s2 + c2 + 1] += 1
    for c in range(ncell):
        start[c + 1] += start[c]  # start[c + 1] = end of cell c
    order = np.empty(n, np.int32)
    for i in range(n - 1, -1, -1):  # serial, last particle first: each cell ends up ascending
        c0, c1, c2 = _cell_of(x, i, lo, cell, shape)
        c = (c0 * s1 + c1) * s2 + c2 + 1
        start[c] -= 1
        order[start[c]] = i
    for c in range(ncell):  # now start[c + 1] = first of cell c: shift down by one
        start[c] = start[c + 1]
    start[ncell] = n
    return order, start


@nb.njit(cache=True)
def _visit(i, x, lo, cell, shape, order, start, r2max, out, count_only, pos):
    """Scan the 3^dim cells around particle i; count neighbours or write them from ``pos``."""
    dim = x.shape[1]
    n_found = 0
    cx, cy, cz = _cell_of(x, i, lo, cell, shape)
    for ax in range(max(cx - 1, 0), min(cx + 2, shape[0])):
        for ay in range(max(cy - 1, 0), min(cy + 2, shape[1])):
            for az in range(max(cz - 1, 0), min(cz + 2, shape[2])):
                c = (ax * shape[1] + ay) * shape[2] + az
                for k in range(start[c], start[c + 1]):
                    j = order[k]
                    if j == i:
                        continue
                    r2 = 0.0
                    for d in range(dim):
                        dd = x[j, d] - x[i, d]
                        r2 += dd * dd
                    if r2 < r2max:
                        if not count_only:
                            out[pos + n_found] = j
                        n_found += 1
    return n_found


@nb.njit(cache=True, inline="always")
def _sort_row(indices, lo, hi):
    """Insertion sort of one (short) CSR row: sorted rows make the output order-independent."""
    for a in range(lo + 1, hi):
        v = indices[a]
        b = a - 1
        while b >= lo and indices[b] > v:
            indices[b + 1] = indices[b]
            b -= 1
        indices[b + 1] = v


@nb.njit(parallel=True, cache=True)
def _csr(x, lo, cell, shape, order, start, radius):
    """The CSR rows: a counting pass (each row's count in offsets[i + 1]), a prefix sum in
    place, and a filling pass."""
    n = x.shape[0]
    r2max = radius * radius
    offsets = np.zeros(n + 1, np.int64)
    dummy = np.empty(0, np.int32)
    for i in nb.prange(n):
        offsets[i + 1] = _visit(i, x, lo, cell, shape, order, start, r2max, dummy, True, 0)
    for i in range(n):
        offsets[i + 1] += offsets[i]
    indices = np.empty(offsets[n], np.int32)
    for i in nb.prange(n):
        first = offsets[i]
        _visit(i, x, lo, cell, shape, order, start, r2max, indices, False, first)
        _sort_row(indices, first, offsets[i + 1])
    return offsets, indices


def neighbor_csr(x: Array, radius: float, cell: float | None = None) -> tuple[Array, Array]:
    """All pairs closer than ``radius`` [m], as CSR ``(offsets (N+1,) int64, indices (M,) int32)``.

    ``x``: positions [m], shape (N, dim), dim 2 or 3. Cost O(N) for bounded density. ``cell``
    [m] (>= radius, default radius): the grid's cell size; a search radius much below the
    particle spacing is cheaper on cells of about the spacing (fewer, fuller cells).
    """
    x = np.ascontiguousarray(x, dtype=np.float64)
    if x.ndim != 2 or x.shape[1] not in (2, 3):
        raise InputError("positions", x.shape, "an array of shape (N, 2) or (N, 3)")
    if not (radius > 0.0 and np.isfinite(radius)):
        raise InputError("radius", radius, "a finite number > 0")
    if cell is not None and not (cell >= radius and np.isfinite(cell)):
        raise InputError("cell", cell, f"a finite cell size >= the radius {radius:g} m")
    if x.shape[0] == 0:
        return np.zeros(1, np.int64), np.zeros(0, np.int32)
    lo, cells, shape = _cell_grid(x, radius if cell is None else float(cell))
    order, start = _bin(x, lo, cells, shape)
    return _csr(x, lo, cells, shape, order, start, float(radius))


#: Row blocks of the parallel maxima (a maximum is exact in any order: thread-count free).
MAX_BLOCKS = 64


@nb.njit(parallel=True, cache=True)
def max_move2(x: Array, x_built: Array) -> float:
    """max_i |x_i - x_built_i|^2 [m^2] over the rows of ``x_built`` (N, dim), without the
    temporaries of the NumPy form: the Verlet lists' rebuild test, every step."""
    n = x_built.shape[0]
    part = np.zeros(MAX_BLOCKS)
    for b in nb.prange(MAX_BLOCKS):
        out = 0.0
        for i in range(b * n // MAX_BLOCKS, (b + 1) * n // MAX_BLOCKS):
            s = 0.0
            for d in range(x_built.shape[1]):
                s += (x[i, d] - x_built[i, d]) ** 2
            out = max(out, s)
        part[b] = out
    return part.max()


def brute_force_csr(x: Array, radius: float) -> tuple[Array, Array]:
    """The O(N^2) oracle for :func:`neighbor_csr` (tests only)."""
    x = np.asarray(x, float)
    d2 = np.sum((x[:, None, :] - x[None, :, :]) ** 2, axis=-1)
    np.fill_diagonal(d2, np.inf)
    rows = [np.flatnonzero(row < radius * radius).astype(np.int32) for row in d2]
    offsets = np.zeros(len(rows) + 1, np.int64)
    offsets[1:] = np.cumsum([r.size for r in rows])
    indices = np.concatenate(rows) if rows else np.zeros(0, np.int32)
    return offsets, indices.astype(np.int32)


# ---------------------------------------------------------------------------------------------
# Periodic boxes (added for the fluid, issue 4): the same CSR, with minimum-image distances


def minimum_image(d: Array, period: Array) -> Array:
    """Separation vectors ``d`` (M, dim) [m] wrapped to the nearest image; ``period`` (dim,) is
    the box length along each periodic axis and 0 along the others."""
    out = np.array(d, dtype=np.float64, copy=True)
    for a in range(out.shape[1]):
        if period[a] > 0.0:
            out[:, a] -= period[a] * np.round(out[:, a] / period[a])
    return out


def _periodic_grid(x: Array, radius: float, lower: Array, period: Array):
    """Grid lower corner (3,), cell sizes (3,), shape (3,) and the wrapped positions for a
    periodic search.

    Along a periodic axis the box [lower, lower + period) is cut into floor(period/radius)
    cells (at least 3, so that the 3 cells around a particle are distinct); along the others
    the grid spans the points as in :func:`neighbor_csr`.
    """
    if not np.all(np.isfinite(x)):
        bad = int(np.flatnonzero(~np.all(np.isfinite(x), axis=1))[0])
        raise SimulationError(
            f"neighbour search: particle {bad} has a non-finite position {x[bad]}"
        )
    dim = x.shape[1]
    xw = x.copy()
    shape = np.ones(3)
    lo = np.zeros(3)
    cell = np.full(3, float(radius))
    for a in range(dim):
        if period[a] > 0.0:
            n_cells = int(np.floor(period[a] / radius))
            if n_cells < 3:
                raise InputError(
                    f"periodic box length along axis {a}",
                    float(period[a]),
                    f"at least 3 search radii ({3 * radius:g} m)",
                )
            xw[:, a] = lower[a] + np.mod(x[:, a] - lower[a], period[a])
            lo[a], cell[a], shape[a] = lower[a], period[a] / n_cells, n_cells
        else:
            lo[a] = x[:, a].min()
            shape[a] = np.floor((x[:, a].max() - lo[a]) / radius) + 1.0
    _check_grid(xw, shape, radius)  # in floats, as in _cell_grid
    return lo, cell, shape.astype(np.int64), np.ascontiguousarray(xw)


@nb.njit(cache=True)
def _visit_periodic(i, x, lo, cell, shape, periodic, period, order, start, r2max, out, count, pos):
    """As :func:`_visit`, with the cell index wrapped and the distance taken to the nearest image
    along the periodic axes."""
    dim = x.shape[1]
    n_found = 0
    first = np.empty(3, np.int64)
    last = np.empty(3, np.int64)
    c = _cell_of(x, i, lo, cell, shape)
    for a in range(3):
        if periodic[a]:
            first[a], last[a] = c[a] - 1, c[a] + 2
        else:
            first[a], last[a] = max(c[a] - 1, 0), min(c[a] + 2, shape[a])
    for ax in range(first[0], last[0]):
        bx = ax % shape[0]
        for ay in range(first[1], last[1]):
            by = ay % shape[1]
            for az in range(first[2], last[2]):
                cid = (bx * shape[1] + by) * shape[2] + az % shape[2]
                for k in range(start[cid], start[cid + 1]):
                    j = order[k]
                    if j == i:
                        continue
                    r2 = 0.0
                    for d in range(dim):
                        dd = x[j, d] - x[i, d]
                        if period[d] > 0.0:
                            dd -= period[d] * np.rint(dd / period[d])
                        r2 += dd * dd
                    if r2 < r2max:
                        if not count:
                            out[pos + n_found] = j
                        n_found += 1
    return n_found


@nb.njit(parallel=True, cache=True)
def _csr_periodic(x, lo, cell, shape, periodic, period, order, start, radius):
    """As :func:`_csr`, with :func:`_visit_periodic`."""
    n = x.shape[0]
    r2max = radius * radius
    offsets = np.zeros(n + 1, np.int64)
    dummy = np.empty(0, np.int32)
    for i in nb.prange(n):
        offsets[i + 1] = _visit_periodic(
            i, x, lo, cell, shape, periodic, period, order, start, r2max, dummy, True, 0
        )
    for i in range(n):
        offsets[i + 1] += offsets[i]
    indices = np.empty(offsets[n], np.int32)
    for i in nb.prange(n):
        first = offsets[i]
        _visit_periodic(
            i, x, lo, cell, shape, periodic, period, order, start, r2max, indices, False, first
        )
        _sort_row(indices, first, offsets[i + 1])
    return offsets, indices


def neighbor_csr_periodic(x: Array, radius: float, lower, period) -> tuple[Array, Array]:
    """:func:`neighbor_csr` in a box that is periodic along some axes.

    ``lower`` (dim,) [m]: the box's lower corner; ``period`` (dim,) [m]: the box length along
    each periodic axis, 0 along the others (which are open, as in :func:`neighbor_csr`). A pair
    is listed when the distance to the nearest periodic image is below ``radius`` [m]; points
    may lie outside the box (they are wrapped for the search, not moved). A periodic length
    must hold at least 3 search radii, so that a pair is never listed twice. Rows are sorted
    ascending; the same answer whatever the thread count.
    """
    x = np.ascontiguousarray(x, dtype=np.float64)
    if x.ndim != 2 or x.shape[1] not in (2, 3):
        raise InputError("positions", x.shape, "an array of shape (N, 2) or (N, 3)")
    if not (radius > 0.0 and np.isfinite(radius)):
        raise InputError("radius", radius, "a finite number > 0")
    dim = x.shape[1]
    lower_a = np.asarray(lower, np.float64).reshape(-1)
    period_a = np.asarray(period, np.float64).reshape(-1)
    if lower_a.size != dim or not np.all(np.isfinite(lower_a)):
        raise InputError("lower", lower, f"{dim} finite coordinates [m]")
    if period_a.size != dim or not np.all(np.isfinite(period_a)) or np.any(period_a < 0):
        raise InputError("period", period, f"{dim} box lengths >= 0 [m] (0: not periodic)")
    if x.shape[0] == 0:
        return np.zeros(1, np.int64), np.zeros(0, np.int32)
    lo, cell, shape, xw = _periodic_grid(x, float(radius), lower_a, period_a)
    periodic = np.zeros(3, np.bool_)
    periodic[:dim] = period_a > 0.0
    order, start = _bin(xw, lo, cell, shape)
    return _csr_periodic(xw, lo, cell, shape, periodic, period_a, order, start, float(radius))


def brute_force_csr_periodic(x: Array, radius: float, period) -> tuple[Array, Array]:
    """The O(N^2) oracle for :func:`neighbor_csr_periodic` (tests only)."""
    x = np.asarray(x, float)
    period = np.asarray(period, float)
    d = x[:, None, :] - x[None, :, :]
    for a in range(x.shape[1]):
        if period[a] > 0:
            d[..., a] -= period[a] * np.round(d[..., a] / period[a])
    d2 = np.sum(d * d, axis=-1)
    np.fill_diagonal(d2, np.inf)
    rows = [np.flatnonzero(row < radius * radius).astype(np.int32) for row in d2]
    offsets = np.zeros(len(rows) + 1, np.int64)
    offsets[1:] = np.cumsum([r.size for r in rows])
    indices = np.concatenate(rows) if rows else np.zeros(0, np.int32)
    return offsets, indices.astype(np.int32)
