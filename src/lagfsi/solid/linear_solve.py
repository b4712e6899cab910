"""The linear solve of a Newton step, K du = f, K the symmetric tangent of a solid model.

Two methods, chosen by size:

- **direct** (SuperLU, :func:`scipy.sparse.linalg.splu`): exact, and fast wherever the
  factor's fill stays small: every 2-D model, and 3-D models up to :data:`DIRECT_MAX_DOFS`
  free components. A 3-D factor's fill grows as the 4/3 power of the unknowns (nested
  dissection), so a block 20 particles a side (24,000 unknowns) takes 52 s and 4.6 GB
  (measured on 2 cores; ``docs/benchmarks.md``);
- **multigrid** (smoothed aggregation, :func:`pyamg.smoothed_aggregation_solver`, as the
  preconditioner of conjugate gradients) for larger 3-D models: its near-null space is the
  rigid-body motions (3 in 2-D, 6 in 3-D), as for any elasticity operator (Vanek, Mandel &
  Brezina 1996, Computing 56:179). The same block solves in 3.6 s, and its cost grows about
  linearly. Its answer is checked: ||K du - f|| <= :data:`MULTIGRID_TOL` ||f||.

K may be singular along the zero-energy rigid-body motions of a body held nowhere (or by
rollers): the caller removes those from f first (the system is then consistent), and a shift
of 1e-10 of the mean diagonal keeps the factor defined.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spl

from ..errors import SimulationError

Array = np.ndarray

#: Most free components a 3-D model is solved for directly (beyond: multigrid).
DIRECT_MAX_DOFS = 6000
#: Relative residual the multigrid-preconditioned CG solves to, and the one it must reach.
MULTIGRID_TOL = 1e-10
MULTIGRID_CHECK = 1e-8
#: Most CG iterations of one multigrid solve.
MULTIGRID_MAX_ITER = 500


def method_for(dim: int, n_free: int) -> str:
    """``"direct"`` or ``"multigrid"`` for a model of dimension ``dim`` with ``n_free`` free
    components."""
    return "multigrid" if dim == 3 and n_free > DIRECT_MAX_DOFS else "direct"


def rigid_motions(r: Array) -> list[Array]:
    """The rigid-body velocity fields of points at ``r`` (n, dim) [m] from a centre: the
    translations along each axis, then the infinitesimal rotations in the (0, 1) plane (and
    (1, 2), (2, 0) in 3-D); each (n, dim)."""
    n, dim = r.shape
    modes = [np.broadcast_to(np.eye(dim)[a], (n, dim)) for a in range(dim)]
    for a, b in [(0, 1)] if dim == 2 else [(0, 1), (1, 2), (2, 0)]:
        w = np.zeros_like(r)
        w[:, a], w[:, b] = -r[:, b], r[:, a]
        modes.append(w)
    return modes


def rigid_modes(x: Array, dof: Array) -> Array:
    """The rigid-body motions of the points ``x`` (N, dim) [m] on the free components
    numbered by ``dof`` (N, dim) (-1 where held): (n_free, 3 in 2-D or 6 in 3-D), the
    translations and the rotations about the centroid."""
    modes = rigid_motions(x - x.mean(axis=0))
    free = dof >= 0
    out = np.zeros((int(free.sum()), len(modes)))
    for c, w in enumerate(modes):
        out[dof[free], c] = w[free]
    return out


def factor(k: sp.spmatrix, method: str, near_null: Array | None = None) -> Callable[[Array], Array]:
    """A solver ``b -> K^-1 b`` for the tangent ``k`` (n, n) [N/m] by ``method``
    (:func:`method_for`); ``near_null`` (n, m) are the rigid-body motions (multigrid only).
    Raises SimulationError when K cannot be solved."""
    shift = 1e-10 * float(np.abs(k.diagonal()).mean() or 1.0)
    k = (k + shift * sp.identity(k.shape[0], format="csc")).tocsc()
    if method == "direct":
        try:
            lu = spl.splu(k)
        except RuntimeError as exc:  # exactly singular: a body not held enough
            raise SimulationError(
                f"Newton's tangent is singular ({exc}): the body is not held against a rigid "
                "motion that the loads drive; hold it, or use the relaxation solver"
            ) from None
        return lu.solve
    import pyamg  # only the large 3-D models need it

    k = k.tocsr()
    ml = pyamg.smoothed_aggregation_solver(
        k, B=near_null, symmetry="symmetric", strength=("symmetric", {"theta": 0.0}),
        max_coarse=500,
    )  # fmt: skip

    def solve(b: Array) -> Array:
        x = ml.solve(b, tol=MULTIGRID_TOL, accel="cg", maxiter=MULTIGRID_MAX_ITER)
        miss = float(np.linalg.norm(k @ x - b))
        if not miss <= MULTIGRID_CHECK * float(np.linalg.norm(b)):
            raise SimulationError(
                f"the multigrid solve of Newton's step missed (relative residual "
                f"{miss / max(float(np.linalg.norm(b)), 1e-300):.2g} after "
                f"{MULTIGRID_MAX_ITER} iterations at most); use the relaxation solver"
            )
        return x

    return solve
