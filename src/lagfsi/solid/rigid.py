"""Rigid bodies: analytic shapes or bodies made of particles, with prescribed or free motion.

A rigid body is a *shape* (what it occupies), a *motion* (how it moves) and *contact* options
(how it pushes the solid particles). The static description (:class:`RigidBody`) is in the
:class:`~lagfsi.solid.model.Model`; the evolving pose and the contact outputs are flat arrays of the
:class:`~lagfsi.solid.state.State` (``rb_x``, ``rb_Q``, ``rb_v``, ``rb_w``, ``rb_force``,
``rb_torque``, ``f_rigid``). The contact kernel is :func:`lagfsi.solid.rigid_contact.rigid_contact_forces`.

Frames: each body has a reference point x0 (its centre, or centroid; the centre of mass for a
free body) and a body frame that coincides with the world frame at t = 0. The pose is the
reference point's position x_b (dim,) [m] and the rotation Q (dim, dim) taking body-frame
vectors to the world: a body point y is at x_b + Q y.

Shapes, each described by its signed distance phi (negative inside) and outward normal:

=====================  ===========================================================  ======
shape                  phi(y), body frame                                            dim
=====================  ===========================================================  ======
RigidDisk/RigidSphere  |y| - R                                                       2 / 3
RigidCylinder          capped cylinder about an axis (infinite by default)           3
HalfSpace              y . n (the rigid body is the side n points away from)          2, 3
RigidBox               box distance (Quilez), axis-aligned in the body frame          2, 3
ParticleRigid          min over members of the member sphere's (or cube's) distance   2, 3
=====================  ===========================================================  ======

Motion: :class:`Prescribed` (a translation: displacement against time, ramped, or velocity;
the orientation is held) or :class:`Free` (Newton-Euler under the contact force and gravity,
integrated by the same velocity-Verlet step as the particles). Units SI; 2-D masses and
inertias are those of the model's thickness.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ..core import NON_NEGATIVE, POSITIVE, Options, option
from ..errors import InputError, check_finite, check_positive

Array = np.ndarray

# shape codes understood by lagfsi.solid.rigid_contact.rigid_contact_forces
BALL, CYLINDER, HALF_SPACE, BOX, PARTICLES = 0, 1, 2, 3, 4
N_PARAMS = 8


def _vec(field: str, value, dim: int | None = None) -> Array:
    v = np.asarray(value, float)
    if v.ndim != 1 or v.size not in (2, 3) or (dim is not None and v.size != dim):
        want = f"{dim}" if dim else "2 or 3"
        raise InputError(field, value, f"{want} finite coordinates")
    if not np.all(np.isfinite(v)):
        raise InputError(field, value, "finite coordinates")
    return v


# -- shapes -------------------------------------------------------------------------------------
@dataclass(frozen=True)
class RigidDisk:
    """Rigid disk (2-D) of ``radius`` [m] about ``centre`` [m]."""

    centre: Sequence[float]
    radius: float
    dims = (2,)

    def pack(self, dim: int) -> tuple[int, Array, Array, Array, float]:
        x0 = _vec("rigid.centre", self.centre, dim)
        R = check_positive("rigid.radius", self.radius)
        return BALL, _params([R]), np.zeros((1, dim)), x0, R


@dataclass(frozen=True)
class RigidSphere(RigidDisk):
    """Rigid sphere (3-D) of ``radius`` [m] about ``centre`` [m]."""

    dims = (3,)


@dataclass(frozen=True)
class RigidCylinder:
    """Rigid cylinder (3-D): ``radius`` [m] about the line through ``centre`` along ``axis``;
    ``length`` [m] for a capped cylinder (flat ends), infinite by default."""

    centre: Sequence[float]
    radius: float
    axis: Sequence[float] = (0.0, 0.0, 1.0)
    length: float = math.inf
    dims = (3,)

    def pack(self, dim: int) -> tuple[int, Array, Array, Array, float]:
        x0 = _vec("rigid.centre", self.centre, dim)
        R = check_positive("rigid.radius", self.radius)
        a = _vec("rigid.axis", self.axis, 3)
        if np.linalg.norm(a) == 0:
            raise InputError("rigid.axis", self.axis, "a non-zero direction")
        a = a / np.linalg.norm(a)
        half = 0.5 * float(self.length)
        if not half > 0:
            raise InputError("rigid.length", self.length, "a length > 0 m (inf: infinite)")
        bound = math.hypot(R, half)
        return CYLINDER, _params([R, *a, half]), np.zeros((1, dim)), x0, bound


@dataclass(frozen=True)
class HalfSpace:
    """Rigid half-plane (2-D) or half-space (3-D) bounded by the plane through ``point`` [m]
    with unit ``normal`` pointing *out of* the rigid body (towards the solid it supports)."""

    point: Sequence[float]
    normal: Sequence[float]
    dims = (2, 3)

    def pack(self, dim: int) -> tuple[int, Array, Array, Array, float]:
        x0 = _vec("rigid.point", self.point, dim)
        n = _vec("rigid.normal", self.normal, dim)
        if np.linalg.norm(n) == 0:
            raise InputError("rigid.normal", self.normal, "a non-zero direction")
        return HALF_SPACE, _params(n / np.linalg.norm(n)), np.zeros((1, dim)), x0, math.inf


@dataclass(frozen=True)
class RigidBox:
    """Rigid axis-aligned box from ``lower`` to ``upper`` [m] (2 or 3 coordinates)."""

    lower: Sequence[float]
    upper: Sequence[float]
    dims = (2, 3)

    def pack(self, dim: int) -> tuple[int, Array, Array, Array, float]:
        lo = _vec("rigid.lower", self.lower, dim)
        hi = _vec("rigid.upper", self.upper, dim)
        if np.any(hi <= lo):
            raise InputError("rigid.upper", self.upper, f"greater than lower = {self.lower}")
        half = 0.5 * (hi - lo)
        return BOX, _params(half), np.zeros((1, dim)), 0.5 * (lo + hi), float(np.linalg.norm(half))


@dataclass(frozen=True)
class ParticleRigid:
    """A rigid body made of particles: the union of spheres (2-D: disks) of diameter ``size``
    [m] centred at ``points`` (n, dim) [m], or of cubes of side ``size`` (``style="cube"``,
    axis-aligned in the body frame), like the seed paper's 25-particle disk. The reference
    point is the members' centroid. Cost O(members) per solid particle near the body."""

    points: Array
    size: float
    style: str = "sphere"
    dims = (2, 3)

    def pack(self, dim: int) -> tuple[int, Array, Array, Array, float]:
        pts = np.asarray(self.points, float)
        if pts.ndim != 2 or pts.shape[1] != dim or pts.shape[0] == 0:
            raise InputError("rigid.points", pts.shape, f"an array of shape (n >= 1, {dim})")
        if not np.all(np.isfinite(pts)):
            raise InputError("rigid.points", "non-finite", "finite coordinates in m")
        s = check_positive("rigid.size", self.size)
        if self.style not in ("sphere", "cube"):
            raise InputError("rigid.style", self.style, '"sphere" or "cube"')
        x0 = pts.mean(axis=0)
        members = np.ascontiguousarray(pts - x0)
        reach = 0.5 * s * (math.sqrt(dim) if self.style == "cube" else 1.0)
        bound = float(np.max(np.linalg.norm(members, axis=1))) + reach
        style = 0.0 if self.style == "sphere" else 1.0
        return PARTICLES, _params([0.5 * s, style]), members, x0, bound


Shape = RigidDisk | RigidCylinder | HalfSpace | RigidBox | ParticleRigid


def _params(values) -> Array:
    p = np.zeros(N_PARAMS)
    v = np.asarray(values, float)
    p[: v.size] = v
    return p


def semicircle_of_particles(
    centre: Sequence[float], radius: float, count: int, size: float
) -> ParticleRigid:
    """The seed paper's disk (§4.3, Fig. 2): ``count`` particles of ``size`` [m] evenly on
    the lower half of a circle, one particle thick, their outer faces on ``radius`` [m]
    about ``centre`` (one member straight below the centre when ``count`` is odd). For the
    paper's 25 particles of 0.25 m on R = 2 m, neighbours are 0.981 dx apart: a closed ring."""
    c = _vec("rigid.centre", centre, 2)
    angles = np.linspace(-math.pi, 0.0, int(count))
    r = check_positive("rigid.radius", radius) - 0.5 * size
    pts = c + r * np.column_stack([np.cos(angles), np.sin(angles)])
    return ParticleRigid(pts, size)


# -- motion -------------------------------------------------------------------------------------
Path = Sequence[float] | Callable[[float], Sequence[float]]


@dataclass(frozen=True)
class Prescribed:
    """Prescribed translation (the orientation is held).

    ``displacement``: the reference point's displacement [m], a vector (reached over
    ``ramp_time`` [s] by the half-cosine ramp of :func:`lagfsi.solid.conditions.ramp`) or a callable
    ``d(t) -> (dim,)``. ``velocity``: instead, a velocity [m/s] (vector, ramped the same way,
    or callable ``v(t)``). Neither: the body stays where it is. A static solve holds the body
    at its final displacement (or where it is, for a velocity).
    """

    displacement: Path | None = None
    velocity: Path | None = None
    ramp_time: float = 0.0


@dataclass(frozen=True)
class Free:
    """Free rigid-body motion under contact forces and gravity (Newton-Euler).

    ``mass`` [kg]; ``inertia`` about the reference point (the centre of mass) [kg m^2]: a
    number in 2-D (I_zz), in 3-D three principal values or a (3, 3) body-frame tensor.
    ``gravity`` [m/s^2] (dim,); initial ``velocity`` [m/s] and ``angular_velocity`` [rad/s]
    (a number in 2-D, (3,) in 3-D). In 2-D, mass and inertia are per the model's thickness.
    """

    mass: float
    inertia: float | Sequence[float] | Array
    gravity: Sequence[float] | None = None
    velocity: Sequence[float] | None = None
    angular_velocity: float | Sequence[float] | None = None

    @classmethod
    def uniform_disk(cls, radius: float, rho: float, thickness: float = 1.0, **kw) -> Free:
        """A solid disk (2-D) of density ``rho`` [kg/m^3]: m = rho pi R^2 t, I = m R^2 / 2."""
        m = rho * math.pi * radius**2 * thickness
        return cls(m, 0.5 * m * radius**2, **kw)

    @classmethod
    def uniform_sphere(cls, radius: float, rho: float, **kw) -> Free:
        """A solid sphere of density ``rho`` [kg/m^3]: m = 4/3 rho pi R^3, I = 2/5 m R^2."""
        m = rho * 4.0 / 3.0 * math.pi * radius**3
        return cls(m, [0.4 * m * radius**2] * 3, **kw)


@dataclass(frozen=True)
class RigidContact(Options):
    """Penalty contact of a rigid body with the solid particles
    (:mod:`lagfsi.solid.rigid_contact`): the ``contact`` table of a ``[[rigid_bodies]]`` entry.

    The normal penalty is k_c = kappa_r k_cube [N/m], k_cube = (lambda + 2G) dx^(dim-2) t a
    particle cube's axial stiffness: under a contact pressure p the penetration is
    (p / (lambda + 2G)) dx / kappa_r (steel at 1 GPa, kappa_r = 10: 3.6e-4 dx). The stable
    step includes omega_c = sqrt(k_c / m).
    """

    TABLE = "rigid.contact"

    stiffness: float = option(
        10.0, "kappa_r, the normal penalty / a particle cube's axial stiffness", range=POSITIVE
    )
    friction: float = option(0.0, "Coulomb coefficient mu (0: frictionless)", range=NON_NEGATIVE)
    tangential_stiffness: float = option(
        1.0, "the friction stick spring k_t / k_c (Cundall & Strack 1979)", range=POSITIVE
    )


@dataclass
class RigidBody:
    """A resolved rigid body (static data): shape code and parameters, members (particle
    bodies), reference point x0 [m], bounding radius about it [m], motion and contact."""

    name: str
    shape: Shape
    motion: Prescribed | Free
    contact: RigidContact
    kind: int
    params: Array  # (N_PARAMS,)
    members: Array  # (m, dim) body-frame member centres (particle bodies; else a dummy row)
    x0: Array  # (dim,)
    bound: float
    mass: float = math.inf
    inertia: Array | None = None  # (3, 3) body frame; 2-D uses [2, 2]

    @property
    def free(self) -> bool:
        return isinstance(self.motion, Free)


def resolve(name: str, shape, motion, contact, dim: int) -> RigidBody:
    """Check a rigid body's description against the model's dimension and resolve it."""
    if not hasattr(shape, "pack"):
        raise InputError(
            f"rigid[{name}].shape",
            type(shape).__name__,
            "RigidDisk, RigidSphere, RigidCylinder, HalfSpace, RigidBox or ParticleRigid",
        )
    if dim not in shape.dims:
        raise InputError(f"rigid[{name}].shape", type(shape).__name__, f"a shape for dim {dim}")
    motion = Prescribed() if motion is None else motion
    contact = RigidContact() if contact is None else contact
    if not isinstance(contact, RigidContact):
        raise InputError(f"rigid[{name}].contact", contact, "a RigidContact")
    kind, params, members, x0, bound = shape.pack(dim)
    body = RigidBody(name, shape, motion, contact, kind, params, members, x0, bound)
    if isinstance(motion, Prescribed):
        _check_prescribed(name, motion, dim)
    elif isinstance(motion, Free):
        if kind == HALF_SPACE:
            raise InputError(f"rigid[{name}].motion", "Free", "Prescribed for a half-space")
        body.mass = check_positive(f"rigid[{name}].mass", motion.mass)
        body.inertia = _inertia(name, motion.inertia, dim)
        for fld, n in (("gravity", dim), ("velocity", dim)):
            val = getattr(motion, fld)
            if val is not None:
                _vec(f"rigid[{name}].{fld}", val, n)
        if motion.angular_velocity is not None:
            if dim == 2:
                check_finite(f"rigid[{name}].angular_velocity", motion.angular_velocity)
            else:
                _vec(f"rigid[{name}].angular_velocity", motion.angular_velocity, 3)
    else:
        raise InputError(f"rigid[{name}].motion", type(motion).__name__, "Prescribed or Free")
    return body


def _check_prescribed(name: str, m: Prescribed, dim: int) -> None:
    if m.displacement is not None and m.velocity is not None:
        raise InputError(f"rigid[{name}].motion", m, "a displacement or a velocity, not both")
    rt = check_finite(f"rigid[{name}].ramp_time", m.ramp_time)
    if rt < 0:
        raise InputError(f"rigid[{name}].ramp_time", m.ramp_time, "a time >= 0 s")
    for fld in ("displacement", "velocity"):
        val = getattr(m, fld)
        if val is None:
            continue
        v = val(0.0) if callable(val) else val
        _vec(f"rigid[{name}].{fld}", v, dim)


def _inertia(name: str, value, dim: int) -> Array:
    out = np.zeros((3, 3))
    if dim == 2:
        out[2, 2] = check_positive(f"rigid[{name}].inertia", value)
        return out
    v = np.asarray(value, float)
    if v.shape == (3,):
        v = np.diag(v)
    if v.shape != (3, 3) or not np.all(np.isfinite(v)) or not np.allclose(v, v.T):
        raise InputError(f"rigid[{name}].inertia", value, "3 principal values or a symmetric 3x3")
    if np.any(np.linalg.eigvalsh(v) <= 0):
        raise InputError(f"rigid[{name}].inertia", value, "a positive-definite tensor (kg m^2)")
    return v
