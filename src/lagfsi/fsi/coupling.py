"""The fluid–solid interface: the forces between SPH fluid and solid particles, and leaks.

Two methods (:class:`CouplingOptions` ``method``); both give every fluid–solid pair a force
and its exact opposite, so the total momentum of fluid plus solid is conserved to round-off.

**"wall"** (the default): the solid's particles are moving wall particles of the fluid
(Adami, Hu & Adams 2012, J. Comput. Phys. 231:7057; for FSI: Zhang, Rezavand & Hu 2021,
J. Comput. Phys. 429:110028). Each takes the pressure extrapolated from the fluid around it,
p_w = [sum_f p_f W_wf + (g - a_w) . sum_f rho_f x_wf W_wf] / sum_f W_wf (a_w its own
acceleration), a density rho(p_w) from the EOS and a fluid-like mass rho0 dx^dim, and enters
the fluid's continuity and momentum sums (:mod:`lagfsi.fluid.sph`). The force on solid particle w
is the opposite of what it exerts on its fluid neighbours f,

    F_w = + sum_f m_f m_w [(p_f/rho_f^2 + p_w/rho_w^2) + Pi_fw] grad_f W_fw   (- viscous),

so a uniform pressure p pushes on a flat face with p per unit area (the kernel's half-space
integral of grad W is 1/2 on each side, and the two pressure terms add).

**"repulsive"** (the paper's §3): the solid is not part of the fluid's sums; a fluid particle f
closer than r0 = dx to a solid particle s (the distance at which their cubes touch) is pushed
off it with the force "needed to stop it crossing the boundary", which we read as the force
that, over one fluid step dt, cancels the approach speed and removes a fraction kappa of the
overlap:

    F_fs = mu_fs [ max(0, -(v_f - v_s) . n) / dt + kappa (r0 - r) / dt^2 ] n,
    n = (x_f - x_s)/r,  mu_fs = m_f m_s / (m_f + m_s)  (the pair's reduced mass),

and F_sf = -F_fs. kappa = 1/4 (REPULSION_KAPPA) keeps the pair spring's omega dt = sqrt(kappa)
times the square root of the number of contacts well below Verlet's limit of 2.

The "wall" method's data: :func:`with_solid_walls` appends the solid's particles to the
fluid model as moving wall rows, and :class:`CoupledList` rebuilds the fluid's neighbour list
when those rows have moved too.

**Leaks**: a fluid particle closer than dx/2 to a solid particle's centre is inside that
particle's cube: it has crossed into the solid (:func:`solid_leaks`). Only particles that have
all their bonds count: one that has lost a bond (broken, or cut by a pre-crack) is at a crack's
face, and water next to it is water in the crack (between two particles whose bond is broken),
not a leak.

Kernels are gathers over CSR rows sorted ascending (each particle writes only its own row).
SI units; 2-D forces are per metre of depth.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Literal

import numba as nb
import numpy as np

from ..core import (
    Options,
    Range,
    Shape,
    option,
    row_point,
    separation,
)
from ..fluid import FluidModel, FluidState, VerletList
from ..solid import DEFAULT_SAFETY, MAX_COURANT, Model

Array = np.ndarray

#: Fraction of the overlap the paper-style repulsion removes per fluid step.
REPULSION_KAPPA = 0.25


@dataclass(frozen=True)
class CouplingOptions(Options):
    """Choices of the fluid–solid coupling: the ``[coupling]`` table of a coupled case file
    (module docstring for the equations)."""

    TABLE = "coupling"

    method: Literal["wall", "repulsive"] = option(
        "wall",
        "'wall' (the solid's particles are moving Adami wall particles of the fluid) or "
        "'repulsive' (the seed paper's repulsion)",
    )
    substeps: int | None = option(
        None,
        "solid sub-steps per fluid step; none: the fewest that keep the solid step at or "
        "below solid_safety dx / c_P",
        range=Range(1, None),
    )
    solid_safety: float = option(
        DEFAULT_SAFETY,
        "the solid's Courant number (docs/validation.md §9)",
        range=Range(0.0, MAX_COURANT, low_open=True),
    )
    container: Shape | None = option(
        None,
        "a shape (reference frame) the fluid must stay inside, e.g. the disk a closed vessel "
        "encloses: a fluid particle outside it stops the run as a leak",
    )
    wall_acceleration: Literal["solid", "none"] = option(
        "solid",
        "'wall' method: the solid particles' acceleration a_w in the Adami extrapolation, the "
        "solid's own ('solid') or 0 ('none': for a structure about as light as the water, "
        "where the term's feedback runs away; docs/design-notes.md)",
    )
    guard_solid: bool = option(
        False,
        "'wall' method, with the fluid's wall_guard on: guard the solid's particles too (a "
        "fluid particle closer than sqrt(dim) dx / 2 is pushed off, the push's reaction added "
        "to the interface force, so momentum stays conserved); for thin structures in a "
        "flow, where the extrapolated wall pressure alone lets a particle through",
    )


def with_solid_walls(fluid: FluidModel, solid: Model, guard: bool = False) -> FluidModel:
    """The fluid model with the solid's particles appended as moving wall rows ("wall"
    coupling): fluid-like masses rho0 dx^dim, initial positions the solid's reference X;
    ``guard``: the fluid's wall guard acts on them too (CouplingOptions.guard_solid)."""
    n_s = solid.n
    rho0 = fluid.fluid.rho0
    mass = np.concatenate([fluid.mass, np.full(n_s, rho0 * fluid.dx**fluid.dim)])
    return replace(
        fluid,
        mass=mass,
        wall_x=np.ascontiguousarray(np.concatenate([fluid.wall_x, solid.X])),
        wall_v=np.ascontiguousarray(np.concatenate([fluid.wall_v, np.zeros_like(solid.X)])),
        wall_a=np.ascontiguousarray(np.concatenate([fluid.wall_a, np.zeros_like(solid.X)])),
        wall_names=[*fluid.wall_names, "solid"],
        wall_of=np.concatenate([fluid.wall_of, np.full(n_s, len(fluid.wall_names), np.int32)]),
        wall_volume=np.concatenate([fluid.wall_volume, solid.volume / solid.thickness]),
        n_solid_wall=fluid.n_solid_wall + n_s,
        guard_solid=guard,
    )


class CoupledList(VerletList):
    """The fluid's Verlet list, also rebuilt when a solid wall row has moved skin/2."""

    def __init__(self, model: FluidModel, n_solid_rows: int) -> None:
        super().__init__(model)
        self.n_solid_rows = n_solid_rows  # the state's last rows (their first moves with
        # the fluid's row count when open boundaries add and delete fluid rows)
        self.solid_built: Array | None = None

    def needs_rebuild(self, state: FluidState) -> bool:
        if super().needs_rebuild(state) or self.solid_built is None:
            return True
        d = state.x[state.x.shape[0] - self.n_solid_rows :] - self.solid_built
        return bool(np.max(np.einsum("ij,ij->i", d, d), initial=0.0) >= (0.5 * self.skin) ** 2)

    def update(self, state: FluidState, force: bool = False) -> bool:
        rebuilt = super().update(state, force)
        if rebuilt:
            self.solid_built = state.x[state.x.shape[0] - self.n_solid_rows :].copy()
        return rebuilt


@nb.njit(parallel=True, cache=True)
def repulsion_forces(nf, x, v, m, offsets, indices, r0, dt, kappa, out):
    """The paper-style repulsion (module docstring) on every row of a combined fluid + solid
    point set: rows < nf are fluid, the rest solid; each row sums its pairs with rows of the
    other kind closer than ``r0`` [m]. ``dt`` the fluid step [s]. ``out`` (N, dim) [N].

    The pair force is written in terms of n = (x_i - x_j)/r and the symmetric approach speed,
    so F_ji = -F_ij exactly.
    """
    n, dim = x.shape
    for i in nb.prange(n):
        fluid_i = i < nf
        xi0, xi1, xi2 = row_point(x, i, dim)
        f0 = f1 = f2 = 0.0
        for k in range(offsets[i], offsets[i + 1]):
            j = indices[k]
            if (j < nf) == fluid_i:
                continue
            d0, d1, d2 = separation(xi0, xi1, xi2, x, j, 0.0, 0.0, 0.0, dim)
            r2 = d0 * d0 + d1 * d1 + d2 * d2
            if r2 >= r0 * r0 or r2 == 0.0:
                continue
            r = math.sqrt(r2)
            w0 = v[i, 0] - v[j, 0]
            w1 = v[i, 1] - v[j, 1]
            w2 = (v[i, 2] - v[j, 2]) if dim == 3 else 0.0
            approach = -(w0 * d0 + w1 * d1 + w2 * d2) / r
            mu = m[i] * m[j] / (m[i] + m[j])
            mag = mu * (max(approach, 0.0) / dt + kappa * (r0 - r) / (dt * dt)) / r
            f0 += mag * d0
            f1 += mag * d1
            f2 += mag * d2
        out[i, 0] = f0
        out[i, 1] = f1
        if dim == 3:
            out[i, 2] = f2


@nb.njit(parallel=True, cache=True)
def solid_leaks(nf, first, x, offsets, indices, depth, crack_face, hit):
    """``hit[i]`` = the first row >= ``first`` (a solid particle) closer than ``depth`` [m] to
    fluid row i < nf, else -1: the fluid particle is inside that particle's cube, a leak.

    Solid particle j (row first + j) with ``crack_face[j]`` (it has lost a bond, to fracture or
    to a pre-crack) does not count: it is at a crack's face, and a fluid particle near it is in
    the crack, between two particles whose bond is broken, where the cubes no longer tile the
    solid."""
    dim = x.shape[1]
    for i in nb.prange(nf):
        hit[i] = -1
        xi0, xi1, xi2 = row_point(x, i, dim)
        for k in range(offsets[i + 1] - 1, offsets[i] - 1, -1):
            j = indices[k]
            if j < first:
                break
            if crack_face[j - first]:
                continue
            d0, d1, d2 = separation(xi0, xi1, xi2, x, j, 0.0, 0.0, 0.0, dim)
            if d0 * d0 + d1 * d1 + d2 * d2 < depth * depth:
                hit[i] = j
                break
