"""Quasi-static solves by Newton's method on a sparse tangent: the implicit static solver.

Equilibrium is f(u) = 0 on the free components, f the total force of the
:class:`~lagfsi.solid.forces.ForceEvaluator` (bonds, unlinked contact, rigid contact, loads)
and u the displacement, its prescribed components held at their final values. Newton's
iteration

    K du = f(u),   K = -df/du on the free components,   u <- u + s du,

with a backtracking line search (s = 1, 1/2, 1/4, ...) that accepts a step when the residual
falls or the potential energy's slope along du, du . f(u + s du), has fallen to 0.8 of its
value at s = 0. The forces are conservative, so du is a descent direction of the energy; the
slope, not the residual, is the test, because a large rotation's first step raises the
residual (a linear step stretches what it rotates) while it is a good step. It stops on the
same residual as dynamic relaxation: ||f_free|| <= tol ||f_load||.

**The tangent** is the force's own derivative by coloured finite differences
(:mod:`.tangent`); it is kept while Newton converges fast and assembled again when it does
not. The step's linear solve is direct in 2-D and for small 3-D models, multigrid-
preconditioned conjugate gradients for large 3-D ones (:mod:`.linear_solve`). A body that is
not held, or held by rollers only, has rigid-body motions that cost no energy (K n = 0): the
steps keep them at rest (no momentum along them, as in dynamic relaxation: they carry no
force).

**Load steps**: the loads and the prescribed displacements can be applied in ``load_steps``
equal increments, each a Newton solve from the last: the path for large rotations.

Dynamic relaxation (:class:`~lagfsi.solid.integrate.Relaxation`) stays for friction, for
which an evaluation changes the state (the stick springs), and for very large 3-D models,
where the tangent would not fit.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.csgraph as csgraph

from ..errors import SimulationError
from . import linear_solve as ls
from . import rigid_motion as rb
from .forces import ForceEvaluator
from .model import Model
from .state import State
from .tangent import Tangent

Array = np.ndarray

#: Largest tangent (stored entries) the solver assembles; a larger model relaxes instead.
MAX_TANGENT_ENTRIES = 40_000_000
#: Newton iterations per load step before giving up.
MAX_NEWTON = 30
#: A rigid-body mode n of a body is a zero-energy mode of the tangent when
#: ||K n|| <= FLOPPY ||n|| mean|diag K|; Newton's steps leave those modes out.
FLOPPY = 1e-6


@dataclass
class NewtonInfo:
    """What a Newton solve did: iterations, tangents assembled, the final residual."""

    iterations: int
    tangents: int
    residual: float
    #: the linear solve, ``"direct"`` or ``"multigrid"`` (:mod:`.linear_solve`)
    method: str = "direct"


class Newton:
    """Newton's method for the static equilibrium of ``model`` (module docstring)."""

    def __init__(self, model: Model, state: State, forces: ForceEvaluator, free: Array) -> None:
        self.model, self.state, self.free = model, state, free
        self.forces = forces
        self.tangent = Tangent(model, state, forces, free)
        self.dof, self.n_free = self.tangent.dof, self.tangent.n_free
        self.method = ls.method_for(model.dim, self.n_free)
        rows = np.repeat(np.arange(model.n), np.diff(model.bond_offsets))
        graph = sp.csr_matrix(
            (np.ones(rows.size), (rows, model.bond_indices)), shape=(model.n,) * 2
        )
        _, label = csgraph.connected_components(graph, directed=False)
        order = np.argsort(label, kind="stable")
        cuts = np.flatnonzero(np.diff(label[order])) + 1
        #: the particles of each bonded body (a connected component of the bonds)
        self.bodies = np.split(order, cuts)

    def floppy_modes(self, k: sp.csc_matrix) -> list[tuple[Array, Array, Array]]:
        """The rigid-body motions that cost no energy: per bonded body (a connected component
        of the bond graph), its translations and rotations about its centre of mass, on its
        free components, those with ||K n|| <= FLOPPY ||n|| mean|diag K| (a body not held, or
        held by rollers only). Returns [(free dofs of the body, sqrt of their masses, modes
        Q (m, r))], Q orthonormal in the mass-weighted sense (columns of sqrt(m) n)."""
        m, st = self.model, self.state
        x = st.positions(m.X)
        scale = FLOPPY * float(np.abs(k.diagonal()).mean() or 1.0)
        out = []
        for members in self.bodies:
            dofs = self.dof[members]
            held = dofs < 0
            if held.all():
                continue
            mass = m.mass[members][:, None]
            r = x[members] - (mass * x[members]).sum(axis=0) / mass.sum()
            cols = []
            for w in ls.rigid_motions(r):
                w = np.where(held, 0.0, w)
                if not w.any():
                    continue
                vec = np.zeros(self.n_free)
                vec[dofs[~held]] = w[~held]
                if np.linalg.norm(k @ vec) <= scale * np.linalg.norm(vec):
                    cols.append(w[~held])
            if cols:
                root = np.sqrt(np.broadcast_to(mass, held.shape)[~held])
                q, _ = np.linalg.qr(root[:, None] * np.column_stack(cols))
                out.append((dofs[~held], root, q))
        return out

    @staticmethod
    def _balanced(f: Array, modes) -> Array:
        """The force ``f`` less the part that would accelerate a floppy mode (its net force
        and moment, spread over the body by mass, as inertia would take it)."""
        for dofs, root, q in modes:
            f[dofs] -= root * (q @ (q.T @ (f[dofs] / root)))
        return f

    @staticmethod
    def _at_rest(du: Array, modes) -> Array:
        """The step ``du`` less its floppy-mode part: its momentum and angular momentum (the
        mass-weighted projections) are zero, as dynamic relaxation keeps them."""
        for dofs, root, q in modes:
            du[dofs] -= (q @ (q.T @ (root * du[dofs]))) / root
        return du

    def _linear(self, k: sp.csc_matrix, modes) -> Callable[[Array], Array]:
        """The solve of K du = f by the method for this size (:mod:`.linear_solve`)."""
        near_null = None
        if self.method == "multigrid":
            near_null = ls.rigid_modes(self.state.positions(self.model.X), self.dof)
        return ls.factor(k, self.method, near_null)

    def solve(self, residual, tol: float, external: Array | None, callback=None) -> NewtonInfo:
        """Newton to ``residual() <= tol`` with the loads ``external`` (module docstring)."""
        st, mask = self.state, self.free > 0
        self.forces(st, external)
        res = residual()
        lu, it = None, 0
        while res > tol:
            if it >= MAX_NEWTON:
                break
            if lu is None:
                try:
                    k = self.tangent.assemble(external, callback)
                    modes = self.floppy_modes(k)
                    lu = self._linear(k, modes)
                except MemoryError:
                    raise SimulationError(
                        f"Newton's tangent ({self.n_free:,} unknowns) does not fit in memory; "
                        "use the relaxation solver"
                    ) from None
            f = st.force[mask]
            du = self._at_rest(lu(self._balanced(f.copy(), modes)), modes)
            u0 = st.u[mask].copy()
            slope0 = abs(float(du @ f))  # -dPi/ds at s = 0 (Pi the potential energy)
            s = 1.0
            while True:  # line search on the energy's slope along du
                st.u[mask] = u0 + s * du
                self.forces(st, external)
                new = residual()
                slope = abs(float(du @ st.force[mask]))
                if np.isfinite(new) and (new < res or slope <= 0.8 * slope0 or s < 1 / 1024):
                    break
                s *= 0.5
            if not np.isfinite(new):
                raise SimulationError(f"Newton's iteration diverged (residual {new:g})")
            if new > 0.1 * res:  # slow: the tangent is stale, assemble it again
                lu = None
            res = new
            it += 1
            st.step += 1  # a static solve counts its iterations in the step counter
            if callback is not None:
                callback()
        return NewtonInfo(it, self.tangent.assembled, res, self.method)


def impose_static(model: Model, state: State, fraction: float) -> None:
    """Prescribed displacements at ``fraction`` of their final values."""
    for c in model.constraints:
        if c.kind == "displacement":
            state.u[c.idx] = np.where(c.mask, fraction * c.target, state.u[c.idx])
            state.v[c.idx] = 0.0


def newton_static(
    model: Model,
    state: State,
    forces: ForceEvaluator,
    free: Array,
    residual,
    tol: float,
    load_steps: int = 1,
    rigid_displacement: dict | None = None,
    callback=None,
) -> NewtonInfo:
    """The static equilibrium by Newton (module docstring), the loads and prescribed
    displacements applied in ``load_steps`` increments; raises SimulationError if it fails."""
    rb.hold_static(model, state, rigid_displacement)
    state.v[:] = 0.0
    solver = Newton(model, state, forces, free)
    base = forces.constant_ext
    info = NewtonInfo(0, 0, math.inf, solver.method)
    iterations = 0
    for k in range(1, load_steps + 1):
        lam = k / load_steps
        impose_static(model, state, lam)
        external = None if k == load_steps else (lam - 1.0) * base
        info = solver.solve(residual, tol, external, callback)
        iterations += info.iterations
        if info.residual > tol and k < load_steps:
            raise SimulationError(
                f"Newton did not converge in load step {k} of {load_steps} (residual "
                f"{info.residual:.3g} after {info.iterations} iterations); use more load steps"
            )
    info.iterations = iterations
    info.tangents = solver.tangent.assembled
    return info
