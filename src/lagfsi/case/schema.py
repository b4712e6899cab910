"""What every case file shares: reading TOML, the base :class:`Case`, the shape and region
tables, probes and the ``[output]`` table.

Each table is an options class (:mod:`lagfsi.core.options`): its fields are the table's keys,
declared once with their meaning, unit and allowed values, which check the file, name a bad
key by its path (``case.bodies[0].shape.radius``) and generate the reference in
``docs/case-files.md``. The physics' own option classes (``SolidOptions``, ``FluidOptions``,
``CouplingOptions``, the materials and the liquid) are their tables directly.
"""

from __future__ import annotations

import pathlib
import tomllib
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, ClassVar, Literal

import numpy as np

from .. import core as geo
from ..core import NON_NEGATIVE, POSITIVE, Options, Range, from_table, option
from ..errors import InputError

Vec = list[float]


def vector(field: str, v: Any, n: int, what: str = "coordinates in m") -> tuple[float, ...]:
    """``v`` as a tuple of ``n`` floats, or InputError naming ``field``."""
    if v is None or isinstance(v, (int, float)) or len(v) != n:
        raise InputError(field, v, f"{n} {what}")
    return tuple(float(c) for c in v)


def exactly_one_end(spec: Any) -> None:
    """A ``[simulation]`` table's run length: exactly one of ``end_time`` and ``steps``."""
    if (spec.end_time is None) == (spec.steps is None):
        raise InputError(
            f"{spec.table}.end_time", (spec.end_time, spec.steps),
            "exactly one of end_time [s] or steps",
        )  # fmt: skip


# -- the case ---------------------------------------------------------------------------------
class Case:
    """A checked case file: ``spec`` (its top-level table, an options object), ``data`` (the
    parsed TOML), ``folder`` (for relative paths), ``text`` and ``name`` (the file's).

    ``Case.load(path)`` and ``Case.from_dict(data)`` pick the physics from
    ``[simulation] physics`` ("solid" by default, "fluid", "fsi"); each physics' case class
    registers itself here by its ``physics`` name.
    """

    physics: ClassVar[str] = ""
    SPEC: ClassVar[type]
    KINDS: ClassVar[dict[str, type[Case]]] = {}

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        Case.KINDS[cls.physics] = cls

    def __init__(
        self, spec: Any, data: dict, folder: pathlib.Path, text: str = "", name: str = "case"
    ) -> None:
        self.spec = spec
        self.data = data
        self.folder = folder
        self.text = text
        self.name = name

    @classmethod
    def from_dict(cls, data: dict[str, Any], folder: str | pathlib.Path = ".") -> Case:
        """The case a parsed case file describes (``folder``: where its relative paths start)."""
        if not isinstance(data, dict):
            raise InputError("case", data, "a table of case-file tables")
        if cls is Case:
            sim = data.get("simulation")
            physics = sim.get("physics", "solid") if isinstance(sim, dict) else "solid"
            if physics not in Case.KINDS:
                raise InputError(
                    "case.simulation.physics", physics, f"one of {', '.join(Case.KINDS)}"
                )
            return Case.KINDS[physics].from_dict(data, folder)
        folder = pathlib.Path(folder)
        spec = from_table(cls.SPEC, data, "case", cls.converters(data, folder))
        return cls(spec, data, folder)

    @classmethod
    def converters(cls, data: dict, folder: pathlib.Path) -> dict[type, Callable]:
        """Readers of the values that are not plain tables (e.g. a shape given as a table
        where an options class takes a geometry shape)."""
        return {}

    @classmethod
    def load(cls, path: str | pathlib.Path) -> Case:
        """Read and check the case file at ``path``."""
        p = pathlib.Path(path)
        try:
            text = p.read_text()
        except OSError as exc:
            raise InputError(
                "case file", str(p), f"a readable TOML file ({exc.strerror})"
            ) from None
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise InputError("case file", str(p), f"valid TOML ({exc})") from None
        case = cls.from_dict(data, p.parent)
        case.text = text
        case.name = str(p)
        return case


# -- shapes -----------------------------------------------------------------------------------
@dataclass(frozen=True, kw_only=True)
class BoxShape(Options):
    """An axis-aligned box: ``lower`` and ``upper``, or ``counts`` particles from ``origin``."""

    type: Literal["box"] = option(doc="a box")
    lower: Vec | None = option(None, "lower corner", unit="m")
    upper: Vec | None = option(None, "upper corner", unit="m")
    counts: list[int] | None = option(
        None, "particles per axis (instead of lower and upper)", range=Range(1, None)
    )
    origin: Vec | None = option(None, "lower corner of a box given by counts (default 0)", unit="m")


@dataclass(frozen=True, kw_only=True)
class DiskShape(Options):
    """A disk (2-D) or a ball (3-D)."""

    type: Literal["disk", "sphere"] = option(doc="a disk (2-D) or sphere (3-D)")
    centre: Vec = option(doc="centre", unit="m")
    radius: float = option(doc="radius", unit="m", range=POSITIVE)


@dataclass(frozen=True, kw_only=True)
class AnnulusShape(Options):
    """A ring (2-D) or a spherical shell (3-D) between two radii."""

    type: Literal["annulus"] = option(doc="a ring")
    centre: Vec = option(doc="centre", unit="m")
    inner: float = option(doc="inner radius", unit="m", range=NON_NEGATIVE)
    outer: float = option(doc="outer radius", unit="m", range=POSITIVE)


@dataclass(frozen=True, kw_only=True)
class CylinderShape(Options):
    """A solid circular cylinder along a coordinate axis (3-D)."""

    type: Literal["cylinder"] = option(doc="a cylinder (3-D)")
    base: Vec = option(doc="centre of the base face", unit="m")
    axis: Literal[0, 1, 2] = option(doc="the coordinate axis it runs along")
    radius: float = option(doc="radius", unit="m", range=POSITIVE)
    length: float = option(doc="length along the axis", unit="m", range=POSITIVE)


@dataclass(frozen=True, kw_only=True)
class PolygonShape(Options):
    """A simple polygon (2-D)."""

    type: Literal["polygon"] = option(doc="a polygon (2-D)")
    vertices: list[Vec] = option(doc="at least 3 vertices, in order", unit="m")


@dataclass(frozen=True, kw_only=True)
class PointsShape(Options):
    """Explicit particle centres from a CSV file (solid bodies only)."""

    type: Literal["points"] = option(doc="particles from a file")
    file: str = option(
        doc="CSV file, one particle per row: x, y[, z] in m; relative to the case file"
    )


@dataclass(frozen=True, kw_only=True)
class UnionShape(Options):
    """Everything inside any of the parts."""

    type: Literal["union"] = option(doc="a union of shapes")
    parts: list[ShapeSpec] = option(doc="the shapes (tables)")


@dataclass(frozen=True, kw_only=True)
class DifferenceShape(Options):
    """The base shape without the parts in ``minus``."""

    type: Literal["difference"] = option(doc="a shape with holes")
    base: ShapeSpec = option(doc="the shape (a table)")
    minus: list[ShapeSpec] = option(doc="the shapes cut out of it (tables)")


ShapeSpec = (
    BoxShape
    | DiskShape
    | AnnulusShape
    | CylinderShape
    | PolygonShape
    | PointsShape
    | UnionShape
    | DifferenceShape
)
SHAPE_TABLES = (
    BoxShape, DiskShape, AnnulusShape, CylinderShape, PolygonShape, PointsShape, UnionShape,
    DifferenceShape,
)  # fmt: skip


def read_points(spec: PointsShape, field: str, dim: int, folder: pathlib.Path) -> np.ndarray:
    """The (n, dim) particle centres [m] of a ``points`` shape's CSV file."""
    try:
        pts = np.loadtxt(folder / spec.file, delimiter=",", ndmin=2, comments="#")
    except (OSError, ValueError) as exc:
        raise InputError(
            f"{field}.file", spec.file, f"a CSV file of x, y[, z] rows in m ({exc})"
        ) from None
    if pts.shape[1] != dim:
        raise InputError(
            f"{field}.file", spec.file, f"{dim} columns (x, y{', z' if dim == 3 else ''})"
        )
    return pts


def build_shape(spec: Any, field: str, dim: int, dx: float):
    """The geometry shape (:mod:`lagfsi.core.geometry`) a shape table describes."""
    if isinstance(spec, BoxShape):
        if spec.counts is not None:
            if spec.lower is not None or spec.upper is not None:
                raise InputError(
                    field, "counts with lower/upper", "either counts (+ origin) or lower and upper"
                )
            if len(spec.counts) != dim:
                raise InputError(f"{field}.counts", spec.counts, f"{dim} integers >= 1")
            origin = None if spec.origin is None else vector(f"{field}.origin", spec.origin, dim)
            return geo.Box.from_counts(spec.counts, dx, origin)
        return geo.Box(
            vector(f"{field}.lower", spec.lower, dim), vector(f"{field}.upper", spec.upper, dim)
        )
    if isinstance(spec, DiskShape):
        return geo.Disk(vector(f"{field}.centre", spec.centre, dim), spec.radius)
    if isinstance(spec, AnnulusShape):
        if spec.inner >= spec.outer:
            raise InputError(f"{field}.inner", spec.inner, f"a radius below outer = {spec.outer}")
        return geo.Annulus(vector(f"{field}.centre", spec.centre, dim), spec.inner, spec.outer)
    if isinstance(spec, CylinderShape):
        if dim != 3:
            raise InputError(
                f"{field}.type", "cylinder", "a 3-D shape only in a 3-D case (use disk in 2-D)"
            )
        return geo.Cylinder(vector(f"{field}.base", spec.base, 3), spec.axis, spec.radius,
                            spec.length)  # fmt: skip
    if isinstance(spec, PolygonShape):
        if dim != 2:
            raise InputError(f"{field}.type", "polygon", "a 2-D shape only in a 2-D case")
        if len(spec.vertices) < 3:
            raise InputError(f"{field}.vertices", spec.vertices, "at least 3 vertices")
        return geo.Polygon(
            [vector(f"{field}.vertices[{k}]", v, 2) for k, v in enumerate(spec.vertices)]
        )
    if isinstance(spec, UnionShape):
        if not spec.parts:
            raise InputError(f"{field}.parts", spec.parts, "at least one shape")
        return geo.Union(
            [build_shape(p, f"{field}.parts[{k}]", dim, dx) for k, p in enumerate(spec.parts)]
        )
    if isinstance(spec, DifferenceShape):
        if not spec.minus:
            raise InputError(f"{field}.minus", spec.minus, "at least one shape")
        return geo.Difference(
            build_shape(spec.base, f"{field}.base", dim, dx),
            [build_shape(p, f"{field}.minus[{k}]", dim, dx) for k, p in enumerate(spec.minus)],
        )
    raise InputError(f"{field}.type", "points", "a geometric shape (points are for solid bodies)")


def shape_converter(dim: int, dx: float) -> Callable[[Any, str], Any]:
    """Reads a shape table where an options class takes a geometry shape (e.g. the
    coupling's ``container``)."""
    from ..core import convert

    def read(value: Any, path: str):
        return build_shape(convert(value, ShapeSpec, path), path, dim, dx)

    return read


# -- regions ----------------------------------------------------------------------------------
@dataclass(frozen=True, kw_only=True)
class FaceRegion(Options):
    """The outermost ``depth`` particle layers on one side of a body."""

    name: str = option(doc="the region's name (conditions and outputs refer to it)")
    type: Literal["face"] = option(doc="a face")
    axis: Literal[0, 1, 2] = option(doc="the axis normal to the face")
    side: Literal["min", "max"] = option(doc="the low or the high end of the axis")
    depth: int = option(1, "particle layers", range=Range(1, None))
    body: str | None = option(None, "only this body's particles")
    invert: bool = option(False, "select the complement instead (within body if given)")


@dataclass(frozen=True, kw_only=True)
class BoxRegion(Options):
    """Particles whose reference position lies in a closed box."""

    name: str = option(doc="the region's name")
    type: Literal["box"] = option(doc="a box")
    lower: Vec = option(doc="lower corner", unit="m")
    upper: Vec = option(doc="upper corner", unit="m")
    body: str | None = option(None, "only this body's particles")
    invert: bool = option(False, "select the complement instead (within body if given)")


@dataclass(frozen=True, kw_only=True)
class SlabRegion(Options):
    """Particles with lo <= X[axis] <= hi."""

    name: str = option(doc="the region's name")
    type: Literal["slab"] = option(doc="a slab")
    axis: Literal[0, 1, 2] = option(doc="the axis across the slab")
    lo: float = option(doc="lower bound", unit="m")
    hi: float = option(doc="upper bound", unit="m")
    body: str | None = option(None, "only this body's particles")
    invert: bool = option(False, "select the complement instead (within body if given)")


@dataclass(frozen=True, kw_only=True)
class AllRegion(Options):
    """Every particle (of a body if given)."""

    name: str = option(doc="the region's name")
    type: Literal["all"] = option(doc="every particle")
    body: str | None = option(None, "only this body's particles")
    invert: bool = option(False, "select the complement instead (within body if given)")


RegionSpec = FaceRegion | BoxRegion | SlabRegion | AllRegion
REGION_TABLES = (FaceRegion, BoxRegion, SlabRegion, AllRegion)


def build_region(r: Any, field: str, dim: int, dx: float) -> geo.Region:
    """The :class:`~lagfsi.core.geometry.Region` a region table describes."""
    if isinstance(r, FaceRegion):
        region = geo.face_region(r.name, r.axis, r.side, r.depth, dx, r.body)
    elif isinstance(r, BoxRegion):
        lo = vector(f"{field}.lower", r.lower, dim)
        hi = vector(f"{field}.upper", r.upper, dim)
        region = geo.box_region(r.name, lo, hi, r.body)
    elif isinstance(r, SlabRegion):
        region = geo.slab_region(r.name, r.axis, r.lo, r.hi, r.body)
    else:
        region = geo.all_region(r.name, r.body)
    if getattr(r, "axis", 0) >= dim:
        raise InputError(f"{field}.axis", r.axis, f"an axis of a {dim}-D case, 0..{dim - 1}")
    if not r.invert:
        return region
    return geo.Region(r.name, lambda X, p=region.predicate: ~np.asarray(p(X), bool), r.body)


# -- outputs ----------------------------------------------------------------------------------
@dataclass(frozen=True, kw_only=True)
class ProbeSpec(Options):
    """A solid particle followed in series.csv: the one nearest a reference point."""

    name: str = option(doc="the probe's name (its series.csv columns)")
    point: Vec = option(doc="reference position; the particle nearest to it is followed", unit="m")


@dataclass(frozen=True, kw_only=True)
class OutputSpec(Options):
    """The ``[output]`` table: what a run writes into its folder, and how often."""

    every: int = option(
        0, "steps between frames (0: the first and last state only)", range=NON_NEGATIVE
    )
    every_time: float = option(
        0.0,
        "simulated time between frames, the first step at or past each mark (0: off)",
        unit="s",
        range=NON_NEGATIVE,
    )
    vtk: bool = option(True, "write ParaView frames (.vtu with a .pvd index)")
    checkpoint_every: int = option(
        0, "steps between checkpoints (0: only on Ctrl-C, SIGTERM or a blow-up)",
        range=NON_NEGATIVE,
    )  # fmt: skip

    def check(self) -> None:
        if self.every and self.every_time:
            raise InputError(
                f"{self.table}.every_time",
                self.every_time,
                "every (steps) or every_time (s), not both",
            )
