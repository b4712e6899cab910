"""The stiffness of a solid model, K = -df/du, by coloured finite differences.

The tangent is the force's own derivative, so it is consistent with every force the
:class:`~lagfsi.solid.forces.ForceEvaluator` sums (bonds of either solid model, unlinked
contact, rigid contact, loads) without a second, hand-derived copy of them. It is assembled
a group of columns at a time (Curtis, Powell & Reid 1974, IMA J. Appl. Math. 13:117): the
force on a particle depends on the displacements within two bond hops of it (its family's
deformation gradients) and on its contact candidates, so particles more than four hops apart
never act on the same row, and one perturbation of all the particles of a *colour* of that
four-hop graph gives all their columns at once. A ghost of a condition at a face moves with
the particle it mirrors (:mod:`lagfsi.solid.conditions`), so a row that reads the ghost
depends on that particle too. A 2-D lattice family with a one-layer reach
needs 81 colours (x 2 components: 162 force evaluations per tangent), a 3-D one 125 (x 3).
"""

from __future__ import annotations

from collections.abc import Callable

import numba as nb
import numpy as np
import scipy.sparse as sp

from .forces import ForceEvaluator
from .model import Model
from .state import State

Array = np.ndarray

#: Finite-difference step of the tangent, times dx.
FD_STEP = 1e-7


def _hops(offsets: Array, indices: Array, n: int, extra: sp.csr_matrix | None) -> sp.csr_matrix:
    """The two-hop dependency graph (with itself) of the bond CSR, plus one hop of ``extra``."""
    rows = np.repeat(np.arange(n), np.diff(offsets))
    a = sp.csr_matrix((np.ones(indices.size, np.int8), (rows, indices)), shape=(n, n))
    a = (a + sp.identity(n, dtype=np.int8, format="csr")).astype(bool).astype(np.int8)
    d = (a @ a).astype(bool)
    if extra is not None:
        d = (d + extra.astype(bool)).astype(bool)
    d = d.tocsr()
    d.sort_indices()
    return d


@nb.njit(cache=True)
def _colour(offsets, indices, n):
    """Greedy colouring of particles so that no two of a colour share a row of the graph
    (offsets, indices): distance-2 in it. Returns (colour (n,), number of colours)."""
    colour = np.full(n, -1, np.int64)
    mark = np.full(n + 1, -1, np.int64)
    ncol = 0
    for i in range(n):
        for k in range(offsets[i], offsets[i + 1]):
            r = indices[k]
            for q in range(offsets[r], offsets[r + 1]):
                c = colour[indices[q]]
                if c >= 0:
                    mark[c] = i
        c = 0
        while mark[c] == i:
            c += 1
        colour[i] = c
        ncol = max(ncol, c + 1)
    return colour, ncol


@nb.njit(cache=True)
def _columns(offsets, indices, colour, c, d, dim, df, dof, out_r, out_c, out_v, pos):
    """The tangent entries of colour ``c``, component ``d``: for every row particle r and its
    neighbour j of that colour, K[(r, a), (j, d)] = -df[r, a] (``df`` already divided by the
    step). Returns the next free position of the output arrays."""
    n = offsets.shape[0] - 1
    for r in range(n):
        for k in range(offsets[r], offsets[r + 1]):
            j = indices[k]
            if colour[j] != c:
                continue
            col = dof[j, d]
            if col < 0:
                continue
            for a in range(dim):
                row = dof[r, a]
                if row < 0:
                    continue
                out_r[pos] = row
                out_c[pos] = col
                out_v[pos] = -df[r, a]
                pos += 1
    return pos


class Tangent:
    """K = -df/du of ``model`` on its free components (``free`` (N, dim), 1 where free).

    ``dof`` (N, dim) numbers the free components 0 .. n_free-1 (-1 where held): the rows and
    columns of K, in [N/m]."""

    def __init__(self, model: Model, state: State, forces: ForceEvaluator, free: Array) -> None:
        self.model, self.state, self.forces, self.free = model, state, forces, free
        self.eps = FD_STEP * model.dx
        mask = free > 0
        self.dof = np.full((model.n, model.dim), -1, np.int64)
        self.dof[mask] = np.arange(int(mask.sum()))
        self.n_free = int(mask.sum())
        self.assembled = 0

    def graph(self) -> tuple[sp.csr_matrix, Array, int]:
        """(the particle dependency graph, each particle's colour, the number of colours) at
        the current positions (the contact candidates move)."""
        d = self.dependencies()
        n = self.model.n
        colour, ncol = _colour(d.indptr.astype(np.int64), d.indices.astype(np.int64), n)
        return d, colour, ncol

    def dependencies(self) -> sp.csr_matrix:
        """Which particles' displacements each particle's force reads (N, N), boolean, at the
        current positions."""
        m, st = self.model, self.state
        contacts = self.forces.contacts
        contacts.update(st.positions(m.X))
        extra = None
        if contacts.indices.size:
            rows = np.repeat(np.arange(m.n), np.diff(contacts.offsets))
            extra = sp.csr_matrix(
                (np.ones(contacts.indices.size, np.int8), (rows, contacts.indices)),
                shape=(m.n, m.n),
            )
            extra = extra + extra.T
        d = _hops(m.bond_offsets, m.bond_indices, m.n, extra)
        if m.ghosts is not None:  # a row that reads a ghost reads the particle it mirrors
            g = m.ghosts
            link = sp.csr_matrix((np.ones(g.idx.size), (g.idx, g.mirror)), shape=(m.n, m.n))
            through = (d.astype(np.float64) @ link).astype(bool)
            d = (d + through + through.T).astype(bool).tocsr()
            d.sort_indices()
        return d

    def entries(self) -> int:
        """The stored entries the tangent would have (an upper bound: held rows count)."""
        return int(self.dependencies().nnz) * self.model.dim**2

    def assemble(
        self, external: Array | None, callback: Callable[[], None] | None = None
    ) -> sp.csc_matrix:
        """K at the current u, (n_free, n_free), under the loads ``external`` (N, dim) [N] or
        the model's own. ``callback()`` runs after each colour, u unperturbed (an interrupt
        may stop it there: the forces are then evaluated again, so the state stays whole)."""
        st, dim = self.state, self.model.dim
        d, colour, ncol = self.graph()
        off, ind = d.indptr.astype(np.int64), d.indices.astype(np.int64)
        self.forces(st, external)
        f0 = st.force.copy()
        cap = int(d.nnz) * dim * dim
        out_r, out_c = np.empty(cap, np.int64), np.empty(cap, np.int64)
        out_v = np.empty(cap)
        pos = 0
        try:
            for c in range(ncol):
                members = colour == c
                for a in range(dim):
                    sel = members & (self.free[:, a] > 0)
                    if not sel.any():
                        continue
                    u0 = st.u[sel, a]
                    st.u[sel, a] += self.eps
                    self.forces(st, external)
                    df = (st.force - f0) / self.eps
                    st.u[sel, a] = u0  # exactly the unperturbed values
                    pos = _columns(off, ind, colour, c, a, dim, df, self.dof, out_r, out_c,
                                   out_v, pos)  # fmt: skip
                if callback is not None:
                    callback()
        finally:
            self.forces(st, external)  # the work arrays of the unperturbed state
        shape = (self.n_free, self.n_free)
        k = sp.csc_matrix((out_v[:pos], (out_r[:pos], out_c[:pos])), shape=shape)
        self.assembled += 1
        return k
