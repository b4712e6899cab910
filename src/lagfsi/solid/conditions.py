"""Boundary conditions by region: prescribed displacement or velocity (fixed and roller are
special cases), surface traction or pressure, and body force.

A user writes the conditions against :class:`~lagfsi.core.geometry.Region` objects; the model
resolves each to particle indices once (:func:`resolve_kinematic`), and the integrator applies
the resolved arrays each step. Units: displacement [m], velocity [m/s], traction and pressure
[Pa], acceleration [m/s^2], time [s].

**Where a prescribed displacement acts** (``at``). ``"particles"``: at the centres of the
region's particles, which move as prescribed. A clamp over two layers then holds a beam as if
it were 0.7 dx longer than its free part (measured against Timoshenko's cantilever, at every
resolution). ``"face"``, for a face region (:func:`~lagfsi.core.geometry.face_region`): at
the face, the plane between the region's layers and the rest of the body. The region's
particles become *ghosts* that continue the body across the face (the ghost-cell treatment of
a Dirichlet boundary): the ghost g of the particle m mirrored across the face has

    u_g = 2 u_face - u_m   on each prescribed component,   u_g = u_m   on each free one,

so u = u_face at the face to second order, and a free component (a roller) has no normal
gradient there. An affine field, a bar's exact solution, continues exactly. The ghosts store
no energy: the solid's energy is that of the other particles, whose deformation gradients
read the ghosts, and the forces are its exact gradient with respect to the free particles
(the ghosts' share folded onto their mirrors by the chain rule, :meth:`Ghosts.fold`). So the
forces stay conservative, Newton's tangent symmetric, and a clamped beam vibrates without
gaining energy. Measured on a cantilever: the clamp acts within 0.05 dx of its face from 4 to
16 particles across (``tests/solid/test_face_conditions.py``). The region must be as deep as
a bond family reaches (a layer at the default horizon), the body must hold a free particle at
every mirror point, and the solid model must be correspondence. The ghosts' own displacement,
as written to the output, is u_face: a clamp does not move.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from scipy.spatial import cKDTree

from ..core import Region
from ..errors import InputError, check_finite

Array = np.ndarray
Value = Sequence[float | None] | Callable[[Array], Array]


@dataclass(frozen=True)
class Displacement:
    """Prescribe displacement components on a region.

    ``value``: per component a number [m] or None (free), e.g. ``(0.0, 1e-6, None)``; or a
    callable ``u(X) -> (n, dim)`` of the reference positions, with ``components`` saying which
    components it prescribes (default all). ``ramp_time`` [s]: reached smoothly over this time
    by ``(1 - cos(pi t / ramp_time))/2``; 0 applies it at once. Static solves use the final value.
    ``at``: where it acts, ``"particles"`` or ``"face"`` (module docstring); at the face, a
    callable value is evaluated at the face points.
    """

    region: Region
    value: Value
    components: Sequence[int] | None = None
    ramp_time: float = 0.0
    at: Literal["particles", "face"] = "particles"


@dataclass(frozen=True)
class Velocity:
    """Prescribe velocity components [m/s] on a region (None = free component)."""

    region: Region
    value: Sequence[float | None]


@dataclass(frozen=True)
class Traction:
    """Surface traction t [Pa] on a region's particles: force t * a_i with a_i = dx^(dim-1)
    (times thickness in 2-D), or ``total_area`` [m^2] shared equally if given."""

    region: Region
    traction: Sequence[float]
    total_area: float | None = None


@dataclass(frozen=True)
class Pressure:
    """Pressure p [Pa] on a region's surface particles, along the inward normal.

    ``normal``: the outward unit normal of a flat face, if given; else each particle's own
    estimate, the normalised -sum_j V_j w_ij X_ij over its bond family (right on smooth curved
    surfaces, tilted at edges and corners).
    """

    region: Region
    pressure: float
    total_area: float | None = None
    normal: Sequence[float] | None = None


@dataclass(frozen=True)
class BodyForce:
    """Body force per unit mass (acceleration) [m/s^2] on a body, or on all bodies if None."""

    acceleration: Sequence[float]
    body: str | None = None


def fixed(region: Region, dim: int, at: str = "particles") -> Displacement:
    """All displacement components held at zero (``at``: see :class:`Displacement`)."""
    return Displacement(region, (0.0,) * dim, at=at)


def roller(
    region: Region,
    axis: int,
    dim: int,
    value: float = 0.0,
    ramp_time: float = 0.0,
    at: str = "particles",
) -> Displacement:
    """Displacement ``value`` [m] along ``axis`` prescribed; the other components free."""
    comps: list[float | None] = [None] * dim
    comps[axis] = value
    return Displacement(region, tuple(comps), ramp_time=ramp_time, at=at)


def ramp(t: float, ramp_time: float) -> float:
    """Smooth ramp 0 -> 1 over ``ramp_time`` (half cosine); 1 if ramp_time == 0."""
    if ramp_time <= 0.0 or t >= ramp_time:
        return 1.0
    return 0.5 * (1.0 - math.cos(math.pi * t / ramp_time))


def ramp_rate(t: float, ramp_time: float) -> float:
    """d ramp / dt [1/s]."""
    if ramp_time <= 0.0 or t >= ramp_time:
        return 0.0
    return 0.5 * math.pi / ramp_time * math.sin(math.pi * t / ramp_time)


@dataclass
class Constraint:
    """A resolved kinematic condition: ``idx`` (n,), ``mask`` (n, dim) bool of prescribed
    components, ``target`` (n, dim) final displacement [m] or velocity [m/s]. ``mirror`` (n,):
    for a condition at the face, the particle each ghost mirrors (None: at the particles)."""

    name: str
    kind: str  # "displacement" | "velocity"
    idx: Array
    mask: Array
    target: Array
    ramp_time: float = 0.0
    mirror: Array | None = None


@dataclass
class Ghosts:
    """The ghosts of every condition at a face: ``idx`` (G,), the particle each mirrors
    ``mirror`` (G,), and ``odd`` (G, dim) bool, the prescribed components (odd mirror)."""

    idx: Array
    mirror: Array
    odd: Array

    @staticmethod
    def of(constraints: Sequence[Constraint]) -> Ghosts | None:
        face = [c for c in constraints if c.mirror is not None]
        if not face:
            return None
        return Ghosts(
            np.concatenate([c.idx for c in face]),
            np.concatenate([c.mirror for c in face]),
            np.concatenate([c.mask for c in face]),
        )

    def own(self, n: int) -> Array:
        """Whose own energy counts, (n,): 1, and 0 for the ghosts (they store none)."""
        w = np.ones(n)
        w[self.idx] = 0.0
        return w

    def fold(self, f: Array) -> None:
        """Fold the ghosts' forces f (N, dim) [N] onto their mirrors, in place: u_g = T u_m + c
        with T = -1 on the prescribed components and +1 on the free ones, so the force on m
        is f_m + T f_g (the chain rule). A ghost keeps (1 - T) f_g, 2 f_g on its prescribed
        components, 0 on its free ones: the supports' reaction, as on held particles."""
        fg = f[self.idx]
        np.add.at(f, self.mirror, np.where(self.odd, -fg, fg))
        f[self.idx] = np.where(self.odd, 2.0 * fg, 0.0)

    def continued(self, a: Array) -> Array:
        """A copy of the (N, dim) field ``a`` (a displacement or a velocity) with each ghost's
        row continued across its face: 2 a_face - a_m on the prescribed components (``a``'s
        own ghost rows hold a_face), a_m on the free ones."""
        out = a.copy()
        out[self.idx] = np.where(self.odd, 2.0 * a[self.idx] - a[self.mirror], a[self.mirror])
        return out


def face_mirror(
    field: str, region: Region, X: Array, idx: Array, dx: float, body_of: Array
) -> tuple[Array, Array]:
    """For a condition at the face of ``region`` (its particles ``idx``): the particle of the
    same body at each one's mirror point across the face (n,), and each one's foot on the face
    (n, dim) [m]. Raises InputError when the region is no face region or a mirror is missing."""
    if region.face is None:
        raise InputError(f"{field}.at", "face", 'a face region (type = "face"), or "particles"')
    axis, side = region.face
    c = X[idx, axis]
    plane = c.max() + 0.5 * dx if side == "min" else c.min() - 0.5 * dx
    points = X[idx].copy()
    points[:, axis] = 2.0 * plane - c
    foot = X[idx].copy()
    foot[:, axis] = plane
    others = np.setdiff1d(np.flatnonzero(body_of == body_of[idx[0]]), idx)
    dist, k = cKDTree(X[others]).query(points) if others.size else (np.full(idx.size, np.inf), None)
    miss = np.flatnonzero(dist > 1e-6 * dx)
    if miss.size:
        raise InputError(
            f"{field}.at",
            "face",
            f"a body with a particle at every mirror point across the face (none at "
            f"{points[miss[0]].tolist()} m, the mirror of particle {int(idx[miss[0]])}); "
            'or at = "particles"',
        )
    return others[k], foot


@dataclass
class Load:
    """A resolved external force: ``idx`` (n,) and constant force ``force`` (n, dim) [N]."""

    name: str
    idx: Array
    force: Array


def _components(field: str, value: Sequence[float | None], dim: int) -> tuple[Array, Array]:
    if isinstance(value, (str, bytes)) or len(value) != dim:
        raise InputError(field, value, f"{dim} components, each a number or None (free)")
    mask = np.array([v is not None for v in value])
    vals = np.array(
        [check_finite(f"{field}[{k}]", v) if v is not None else 0.0 for k, v in enumerate(value)]
    )
    if not mask.any():
        raise InputError(field, value, "at least one prescribed (not None) component")
    return mask, vals


def resolve_kinematic(
    bc: Displacement | Velocity, X: Array, idx: Array, dx: float, body_of: Array
) -> Constraint:
    """Turn a Displacement/Velocity into a Constraint over particles ``idx`` (a condition at
    the face: its ghosts, their mirrors and their targets at the face)."""
    dim = X.shape[1]
    name = bc.region.name
    if isinstance(bc, Displacement) and bc.at != "particles":
        if bc.at != "face":
            raise InputError(f"displacement[{name}].at", bc.at, '"particles" or "face"')
        mirror, foot = face_mirror(f"displacement[{name}]", bc.region, X, idx, dx, body_of)
        value = bc.value
        if callable(value):  # evaluated on the face
            value = lambda _X, f=bc.value, foot=foot: f(foot)  # noqa: E731
        at_face = Displacement(bc.region, value, bc.components, bc.ramp_time)
        con = resolve_kinematic(at_face, X, idx, dx, body_of)
        con.mirror = mirror
        return con
    if isinstance(bc, Velocity):
        mask, vals = _components(f"velocity[{name}].value", bc.value, dim)
        return Constraint(
            name, "velocity", idx, np.tile(mask, (idx.size, 1)), np.tile(vals, (idx.size, 1))
        )
    ramp_time = check_finite(f"displacement[{name}].ramp_time", bc.ramp_time)
    if ramp_time < 0:
        raise InputError(f"displacement[{name}].ramp_time", bc.ramp_time, "a time >= 0 s")
    if callable(bc.value):
        comps = range(dim) if bc.components is None else list(bc.components)
        if any(c not in range(dim) for c in comps):
            raise InputError(
                f"displacement[{name}].components", bc.components, f"indices in 0..{dim - 1}"
            )
        target = np.asarray(bc.value(X[idx]), float).reshape(idx.size, dim)
        if not np.all(np.isfinite(target)):
            raise InputError(
                f"displacement[{name}].value", "non-finite values", "finite displacements in m"
            )
        mask = np.zeros((idx.size, dim), bool)
        mask[:, list(comps)] = True
        return Constraint(name, "displacement", idx, mask, np.where(mask, target, 0.0), ramp_time)
    mask, vals = _components(f"displacement[{name}].value", bc.value, dim)
    return Constraint(
        name,
        "displacement",
        idx,
        np.tile(mask, (idx.size, 1)),
        np.tile(vals, (idx.size, 1)),
        ramp_time,
    )


def resolve_load(bc: Traction | Pressure, idx: Array, particle_area: float, normals: Array) -> Load:
    """Turn a Traction/Pressure into nodal forces [N] on particles ``idx``."""
    name = bc.region.name
    dim = normals.shape[1]
    area = particle_area
    if bc.total_area is not None:
        area = float(bc.total_area) / idx.size
        if not area > 0:
            raise InputError(
                f"traction[{name}].total_area", bc.total_area, "an area > 0 (m^2; m in 2-D)"
            )
    if isinstance(bc, Pressure):
        p = check_finite(f"pressure[{name}].pressure", bc.pressure)
        if bc.normal is None:
            n = normals[idx]
        else:
            n0 = np.asarray(bc.normal, float)
            if n0.shape != (dim,) or not np.all(np.isfinite(n0)) or np.linalg.norm(n0) == 0:
                raise InputError(
                    f"pressure[{name}].normal", bc.normal, f"{dim} finite numbers, not all 0"
                )
            n = np.tile(n0 / np.linalg.norm(n0), (idx.size, 1))
        return Load(name, idx, -p * area * n)
    t = np.asarray(bc.traction, float)
    if t.shape != (dim,) or not np.all(np.isfinite(t)):
        raise InputError(
            f"traction[{name}].traction", bc.traction, f"{dim} finite components in Pa"
        )
    return Load(name, idx, np.tile(t * area, (idx.size, 1)))
