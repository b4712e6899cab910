"""Rigid bodies in case files: the ``[[rigid_bodies]]`` tables (:mod:`lagfsi.solid.rigid`).

Each table (SI units)::

    [[rigid_bodies]]
    name = "disk"
    shape = { type = "disk", centre = [0.0, 4.5], radius = 2.0 }       # m
    motion = { type = "prescribed", displacement = [0.0, -49e-6] }    # m
    contact = { stiffness = 10.0, friction = 0.0 }

The shape is one table per type (the keys of another type are refused); the motion is
``prescribed`` (the default) or ``free``; ``contact`` is
:class:`~lagfsi.solid.RigidContact`. A key that does not belong to the chosen type, or a wrong
value, is refused naming the field, e.g. ``case.rigid_bodies[0].shape.radius``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal

from ..core import NON_NEGATIVE, POSITIVE, Options, Range, option
from ..errors import InputError
from ..solid import (
    Free,
    HalfSpace,
    ModelBuilder,
    ParticleRigid,
    Prescribed,
    RigidBox,
    RigidContact,
    RigidCylinder,
    RigidDisk,
    RigidSphere,
    semicircle_of_particles,
)
from .schema import DiskShape, Vec, vector


# -- shapes: one table per type -----------------------------------------------------------------
@dataclass(frozen=True, kw_only=True)
class RigidCylinderShape(Options):
    """A rigid circular cylinder (3-D), capped if a length is given."""

    type: Literal["cylinder"] = option(doc="a cylinder (3-D)")
    centre: Vec = option(doc="centre", unit="m")
    radius: float = option(doc="radius", unit="m", range=POSITIVE)
    axis: Vec | None = option(None, "direction of the axis (default z)")
    length: float | None = option(None, "length (default infinite)", unit="m", range=POSITIVE)


@dataclass(frozen=True, kw_only=True)
class HalfSpaceShape(Options):
    """A rigid half-space: the side of a plane that ``normal`` points away from."""

    type: Literal["half_space"] = option(doc="a half-space")
    point: Vec = option(doc="a point on the bounding plane", unit="m")
    normal: Vec = option(doc="the plane's normal, pointing out of the rigid body")


@dataclass(frozen=True, kw_only=True)
class RigidBoxShape(Options):
    """A rigid axis-aligned box."""

    type: Literal["box"] = option(doc="a box")
    lower: Vec = option(doc="lower corner", unit="m")
    upper: Vec = option(doc="upper corner", unit="m")


@dataclass(frozen=True, kw_only=True)
class SemicircleSpec(Options):
    """``count`` members evenly on the lower semicircle (the seed paper's disk)."""

    centre: Vec = option(doc="centre of the circle", unit="m")
    radius: float = option(doc="radius of the circle the members' outer faces touch", unit="m",
                           range=POSITIVE)  # fmt: skip
    count: int = option(doc="number of members", range=Range(2, None))


@dataclass(frozen=True, kw_only=True)
class ParticlesShape(Options):
    """A rigid body made of member spheres or cubes, at ``points`` or on a ``semicircle``."""

    type: Literal["particles"] = option(doc="a body of particles")
    size: float = option(doc="member diameter (or cube side)", unit="m", range=POSITIVE)
    points: list[Vec] | None = option(None, "member centres", unit="m")
    semicircle: SemicircleSpec | None = option(None, "members on a semicircle (2-D)")
    style: Literal["sphere", "cube"] = option("sphere", "member shape")


RigidShapeSpec = DiskShape | RigidCylinderShape | HalfSpaceShape | RigidBoxShape | ParticlesShape


# -- motion -------------------------------------------------------------------------------------
@dataclass(frozen=True, kw_only=True)
class PrescribedSpec(Options):
    """A prescribed translation (the orientation is held); neither key: held in place. A static
    solve holds the body at its final displacement."""

    type: Literal["prescribed"] = option("prescribed", "prescribed motion")
    displacement: Vec | None = option(None, "the reference point's displacement", unit="m")
    velocity: Vec | None = option(None, "instead, a velocity", unit="m/s")
    ramp_time: float = option(0.0, "reached over this time (half cosine)", unit="s",
                              range=NON_NEGATIVE)  # fmt: skip


@dataclass(frozen=True, kw_only=True)
class FreeSpec(Options):
    """Free motion under the contact force and gravity (Newton-Euler)."""

    type: Literal["free"] = option(doc="free motion")
    mass: float = option(doc="mass (2-D: per the model's thickness)", unit="kg", range=POSITIVE)
    inertia: float | list[float] = option(
        doc="moment of inertia about the centre: one number I_zz in 2-D, three principal values "
        "in 3-D",
        unit="kg m^2",
        range=POSITIVE,
    )
    gravity: Vec | None = option(None, "gravity", unit="m/s^2")
    velocity: Vec | None = option(None, "initial velocity", unit="m/s")
    angular_velocity: float | Vec | None = option(
        None, "initial angular velocity: one number in 2-D, three in 3-D", unit="rad/s"
    )


RigidMotionSpec = PrescribedSpec | FreeSpec


@dataclass(frozen=True, kw_only=True)
class RigidBodySpec(Options):
    """A ``[[rigid_bodies]]`` table."""

    name: str = option(doc="the body's name (series.csv records the force on it)")
    shape: RigidShapeSpec = option(doc="its shape (a table with a type)")
    motion: RigidMotionSpec = option(factory=PrescribedSpec, doc="its motion (a table)")
    contact: RigidContact = option(factory=RigidContact, doc="its contact with the particles")


def _nonzero(field: str, v: tuple[float, ...]) -> tuple[float, ...]:
    if not any(v):
        raise InputError(field, list(v), "a non-zero direction")
    return v


def rigid_shape(s: Any, field: str, dim: int):
    """The :mod:`lagfsi.solid.rigid` shape a ``shape`` table describes (checked for ``dim``)."""
    if isinstance(s, DiskShape):  # the bodies' disk table: a disk (2-D) or sphere (3-D)
        if s.type != ("disk" if dim == 2 else "sphere"):
            raise InputError(f"{field}.type", s.type, f"a shape for a {dim}-D case")
        centre = vector(f"{field}.centre", s.centre, dim)
        return RigidDisk(centre, s.radius) if dim == 2 else RigidSphere(centre, s.radius)
    if isinstance(s, RigidCylinderShape):
        if dim != 3:
            raise InputError(f"{field}.type", s.type, f"a shape for a {dim}-D case")
        axis = (
            (0.0, 0.0, 1.0) if s.axis is None else vector(f"{field}.axis", s.axis, 3, "components")
        )
        length = math.inf if s.length is None else s.length
        return RigidCylinder(vector(f"{field}.centre", s.centre, 3), s.radius,
                             _nonzero(f"{field}.axis", axis), length)  # fmt: skip
    if isinstance(s, HalfSpaceShape):
        normal = _nonzero(f"{field}.normal", vector(f"{field}.normal", s.normal, dim, "components"))
        return HalfSpace(vector(f"{field}.point", s.point, dim), normal)
    if isinstance(s, RigidBoxShape):
        lo, hi = vector(f"{field}.lower", s.lower, dim), vector(f"{field}.upper", s.upper, dim)
        if any(h <= lo_ for lo_, h in zip(lo, hi, strict=True)):
            raise InputError(f"{field}.upper", s.upper, f"each coordinate above lower = {s.lower}")
        return RigidBox(lo, hi)
    if (s.points is None) == (s.semicircle is None):
        raise InputError(f"{field}.points", s.points, "either points or semicircle (not both)")
    if s.semicircle is not None:
        if dim != 2:
            raise InputError(f"{field}.semicircle", "in 3-D", "a semicircle only in a 2-D case")
        c = s.semicircle
        if c.radius <= 0.5 * s.size:
            raise InputError(f"{field}.semicircle.radius", c.radius, f"> size/2 = {s.size / 2} m")
        centre = vector(f"{field}.semicircle.centre", c.centre, 2)
        pts = semicircle_of_particles(centre, c.radius, c.count, s.size)
        return ParticleRigid(pts.points, s.size, s.style)
    if not s.points:
        raise InputError(f"{field}.points", s.points, "at least one member point")
    pts = [vector(f"{field}.points[{k}]", p, dim) for k, p in enumerate(s.points)]
    return ParticleRigid(pts, s.size, s.style)


def rigid_motion(m: Any, field: str, dim: int) -> Prescribed | Free:
    """The :mod:`lagfsi.solid.rigid` motion a ``motion`` table describes (checked for ``dim``)."""

    def vec(name: str, what: str):
        v = getattr(m, name)
        return None if v is None else vector(f"{field}.{name}", v, dim, what)

    if isinstance(m, PrescribedSpec):
        if m.displacement is not None and m.velocity is not None:
            raise InputError(f"{field}.velocity", m.velocity, "a displacement or a velocity")
        return Prescribed(vec("displacement", "components in m"),
                          vec("velocity", "components in m/s"), m.ramp_time)  # fmt: skip
    if dim == 2:
        if not isinstance(m.inertia, float):
            raise InputError(f"{field}.inertia", m.inertia, "one number I_zz in kg m^2 (2-D)")
        inertia = m.inertia
    else:
        inertia = vector(f"{field}.inertia", m.inertia, 3, "principal values in kg m^2")
    w = m.angular_velocity
    if w is not None:
        if dim == 2 and not isinstance(w, float):
            raise InputError(f"{field}.angular_velocity", w, "one number in rad/s (2-D)")
        if dim == 3:
            w = vector(f"{field}.angular_velocity", w, 3, "components in rad/s")
    return Free(m.mass, inertia, vec("gravity", "components in m/s^2"),
                vec("velocity", "components in m/s"), w)  # fmt: skip


def add_rigid_bodies(builder: ModelBuilder, bodies: list[RigidBodySpec]) -> None:
    """Add the case's ``[[rigid_bodies]]`` to ``builder`` (:meth:`ModelBuilder.add_rigid`)."""
    dim = builder.dim
    for k, body in enumerate(bodies):
        field = f"case.rigid_bodies[{k}]"
        shape = rigid_shape(body.shape, f"{field}.shape", dim)
        motion = rigid_motion(body.motion, f"{field}.motion", dim)
        try:
            builder.add_rigid(body.name, shape, motion, body.contact)
        except InputError as exc:  # e.g. a name taken: say which table
            raise InputError(f"{field} ({exc.field})", exc.value, exc.allowed) from None
