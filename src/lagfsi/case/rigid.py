"""Rigid bodies in case files: the ``[[rigid_bodies]]`` tables (:mod:`lagfsi.rigid`).

Each table (SI units)::

    [[rigid_bodies]]
    name = "disk"
    shape = { type = "disk", centre = [0.0, 4.5], radius = 2.0 }       # m
    motion = { type = "prescribed", displacement = [0.0, -49e-6] }    # m
    contact = { stiffness = 10.0, friction = 0.0 }

Shapes (the :mod:`lagfsi.rigid` constructors):

- ``disk`` (2-D) / ``sphere`` (3-D): ``centre`` [m], ``radius`` [m];
- ``cylinder`` (3-D): ``centre``, ``radius``, ``axis`` (a direction, default z), ``length``
  [m] (capped; infinite if left out);
- ``half_space``: ``point`` [m] on the bounding plane, ``normal`` out of the rigid body;
- ``box``: ``lower``, ``upper`` [m];
- ``particles``: members of diameter (or cube side) ``size`` [m] at ``points`` [[x, y(, z)],
  ...] [m], or on a semicircle ``semicircle = { centre, radius, count }`` (2-D; the seed
  paper's 25-particle disk, :func:`lagfsi.rigid.semicircle_of_particles`); ``style`` "sphere"
  or "cube".

Motions: ``prescribed`` with ``displacement`` [m] or ``velocity`` [m/s] (a vector each,
reached over ``ramp_time`` [s]; neither: held in place; a static solve holds the body at its
final displacement), or ``free`` with ``mass`` [kg], ``inertia`` [kg m^2] (2-D: one number
per the model's thickness; 3-D: three principal values), ``gravity`` [m/s^2], ``velocity``
[m/s], ``angular_velocity`` [rad/s]. Contact: ``stiffness`` kappa_r (penalty / a particle
cube's stiffness), ``friction`` mu, ``tangential_stiffness`` k_t / k_c.

A key that does not belong to the chosen type, or a wrong value, is refused with an
:class:`~lagfsi.errors.InputError` naming the field, e.g. ``case.rigid_bodies[0].shape.radius``.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field

from ..errors import InputError
from ..solid import rigid as rb
from ..solid.model import ModelBuilder

PosFloat = Annotated[float, Field(gt=0, allow_inf_nan=False)]
Finite = Annotated[float, Field(allow_inf_nan=False)]
Vec = list[Finite]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=False)


class SemicircleSpec(_Strict):
    centre: Vec
    radius: PosFloat
    count: Annotated[int, Field(ge=2)]


# One flat table per kind (like case.RegionSpec), so that an error's path is plain
# (shape.radius), and the keys each type takes are checked when the body is built.
class RigidShapeSpec(_Strict):
    type: Literal["disk", "sphere", "cylinder", "half_space", "box", "particles"]
    centre: Vec | None = None
    radius: PosFloat | None = None
    axis: Vec | None = None
    length: PosFloat | None = None
    point: Vec | None = None
    normal: Vec | None = None
    lower: Vec | None = None
    upper: Vec | None = None
    points: list[Vec] | None = None
    semicircle: SemicircleSpec | None = None
    size: PosFloat | None = None
    style: Literal["sphere", "cube"] = "sphere"


class RigidMotionSpec(_Strict):
    type: Literal["prescribed", "free"] = "prescribed"
    displacement: Vec | None = None
    velocity: Vec | None = None
    ramp_time: Annotated[float, Field(ge=0, allow_inf_nan=False)] = 0.0
    mass: PosFloat | None = None
    inertia: PosFloat | list[PosFloat] | None = None
    gravity: Vec | None = None
    angular_velocity: Finite | Vec | None = None


class RigidContactSpec(_Strict):
    stiffness: PosFloat = 10.0
    friction: Annotated[float, Field(ge=0, allow_inf_nan=False)] = 0.0
    tangential_stiffness: PosFloat = 1.0


class RigidBodySpec(_Strict):
    name: str
    shape: RigidShapeSpec
    motion: RigidMotionSpec = RigidMotionSpec()
    contact: RigidContactSpec = RigidContactSpec()


_SHAPE_KEYS = {
    "disk": ({"centre", "radius"}, set(), (2,)),
    "sphere": ({"centre", "radius"}, set(), (3,)),
    "cylinder": ({"centre", "radius"}, {"axis", "length"}, (3,)),
    "half_space": ({"point", "normal"}, set(), (2, 3)),
    "box": ({"lower", "upper"}, set(), (2, 3)),
    "particles": ({"size"}, {"points", "semicircle", "style"}, (2, 3)),
}
_MOTION_KEYS = {
    "prescribed": {"displacement", "velocity", "ramp_time"},
    "free": {"mass", "inertia", "gravity", "velocity", "angular_velocity"},
}


def _check_keys(field: str, spec: BaseModel, kind: str, allowed: set, required: set) -> None:
    for key in sorted(spec.model_fields_set - allowed - required - {"type"}):
        raise InputError(
            f"{field}.{key}", getattr(spec, key), f"no such key for type {kind!r}: one of "
            f"{sorted(allowed | required)}"
        )  # fmt: skip
    for key in sorted(required):
        if getattr(spec, key) is None:
            raise InputError(f"{field}.{key}", None, f"a value for type {kind!r}")


def _vec(field: str, v, n: int, what: str = "coordinates in m") -> tuple[float, ...]:
    if v is None or isinstance(v, (int, float)) or len(v) != n:
        raise InputError(field, v, f"{n} {what}")
    return tuple(float(c) for c in v)


def _nonzero(field: str, v: tuple[float, ...]) -> tuple[float, ...]:
    if not any(v):
        raise InputError(field, list(v), "a non-zero direction")
    return v


def rigid_shape(s: RigidShapeSpec, field: str, dim: int):
    """The :mod:`lagfsi.rigid` shape a ``shape`` table describes (checked for ``dim``)."""
    required, optional, dims = _SHAPE_KEYS[s.type]
    if dim not in dims:
        raise InputError(f"{field}.type", s.type, f"a shape for a {dim}-D case")
    _check_keys(field, s, s.type, optional, required)
    if s.type in ("disk", "sphere"):
        return rb.RigidDisk(_vec(f"{field}.centre", s.centre, dim), s.radius) if dim == 2 else (
            rb.RigidSphere(_vec(f"{field}.centre", s.centre, dim), s.radius)
        )  # fmt: skip
    if s.type == "cylinder":
        axis = (0.0, 0.0, 1.0) if s.axis is None else _vec(f"{field}.axis", s.axis, 3, "components")
        return rb.RigidCylinder(
            _vec(f"{field}.centre", s.centre, 3),
            s.radius,
            _nonzero(f"{field}.axis", axis),
            math.inf if s.length is None else s.length,
        )
    if s.type == "half_space":
        normal = _vec(f"{field}.normal", s.normal, dim, "components")
        return rb.HalfSpace(
            _vec(f"{field}.point", s.point, dim), _nonzero(f"{field}.normal", normal)
        )
    if s.type == "box":
        lo, hi = _vec(f"{field}.lower", s.lower, dim), _vec(f"{field}.upper", s.upper, dim)
        if any(h <= lo_ for lo_, h in zip(lo, hi, strict=True)):
            raise InputError(f"{field}.upper", s.upper, f"each coordinate above lower = {s.lower}")
        return rb.RigidBox(lo, hi)
    if (s.points is None) == (s.semicircle is None):
        raise InputError(f"{field}.points", s.points, "either points or semicircle (not both)")
    if s.semicircle is not None:
        if dim != 2:
            raise InputError(f"{field}.semicircle", "in 3-D", "a semicircle only in a 2-D case")
        c = s.semicircle
        if c.radius <= 0.5 * s.size:
            raise InputError(f"{field}.semicircle.radius", c.radius, f"> size/2 = {s.size / 2} m")
        pts = rb.semicircle_of_particles(_vec(f"{field}.semicircle.centre", c.centre, 2),
                                         c.radius, c.count, s.size)  # fmt: skip
        return rb.ParticleRigid(pts.points, s.size, s.style)
    if not s.points:
        raise InputError(f"{field}.points", s.points, "at least one member point")
    pts = [_vec(f"{field}.points[{k}]", p, dim) for k, p in enumerate(s.points)]
    return rb.ParticleRigid(pts, s.size, s.style)


def rigid_motion(m: RigidMotionSpec, field: str, dim: int) -> rb.Prescribed | rb.Free:
    """The :mod:`lagfsi.rigid` motion a ``motion`` table describes (checked for ``dim``)."""
    if m.type == "prescribed":
        _check_keys(field, m, m.type, _MOTION_KEYS["prescribed"], set())
        if m.displacement is not None and m.velocity is not None:
            raise InputError(f"{field}.velocity", m.velocity, "a displacement or a velocity")
        disp = None if m.displacement is None else _vec(f"{field}.displacement", m.displacement, dim, "components in m")  # fmt: skip
        vel = None if m.velocity is None else _vec(f"{field}.velocity", m.velocity, dim, "components in m/s")  # fmt: skip
        return rb.Prescribed(disp, vel, m.ramp_time)
    _check_keys(field, m, m.type, _MOTION_KEYS["free"] - {"mass", "inertia"}, {"mass", "inertia"})
    if dim == 2:
        if not isinstance(m.inertia, (int, float)):
            raise InputError(f"{field}.inertia", m.inertia, "one number I_zz in kg m^2 (2-D)")
        inertia = m.inertia
    else:
        inertia = _vec(f"{field}.inertia", m.inertia, 3, "principal values in kg m^2")
    grav = None if m.gravity is None else _vec(f"{field}.gravity", m.gravity, dim, "components in m/s^2")  # fmt: skip
    vel = None if m.velocity is None else _vec(f"{field}.velocity", m.velocity, dim, "components in m/s")  # fmt: skip
    w = m.angular_velocity
    if w is not None:
        if dim == 2 and not isinstance(w, (int, float)):
            raise InputError(f"{field}.angular_velocity", w, "one number in rad/s (2-D)")
        if dim == 3:
            w = _vec(f"{field}.angular_velocity", w, 3, "components in rad/s")
    return rb.Free(m.mass, inertia, grav, vel, w)


def add_rigid_bodies(builder: ModelBuilder, bodies: list[RigidBodySpec]) -> None:
    """Add the case's ``[[rigid_bodies]]`` to ``builder`` (:meth:`ModelBuilder.add_rigid`)."""
    dim = builder.dim
    for k, body in enumerate(bodies):
        field = f"case.rigid_bodies[{k}]"
        shape = rigid_shape(body.shape, f"{field}.shape", dim)
        motion = rigid_motion(body.motion, f"{field}.motion", dim)
        c = body.contact
        contact = rb.RigidContact(c.stiffness, c.friction, c.tangential_stiffness)
        try:
            builder.add_rigid(body.name, shape, motion, contact)
        except InputError as exc:  # e.g. a name taken: say which table
            raise InputError(f"{field} ({exc.field})", exc.value, exc.allowed) from None
