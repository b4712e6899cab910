"""Case files: TOML -> schema-checked configuration -> model and simulation.

A case file has these tables (SI units throughout; see ``cases/*.toml`` for examples)::

    [simulation]   dim, plane, thickness, dx, mode ("static" | "dynamic"), end_time or steps,
                   dt or safety, tol and max_iter (static)
    [solid]        model, strain, horizon_dx, hourglass, contact_stiffness
    [materials.NAME]  kind = "elastic", E, nu, rho
    [[bodies]]     name, material, shape = {type = "box" | "disk" | "sphere" | "annulus" |
                   "cylinder" | "polygon" | "union" | "difference" | "points", ...}
    [[regions]]    name, type = "face" | "box" | "slab" | "all", ...
    [[conditions]] type = "fixed" | "roller" | "displacement" | "affine_displacement" |
                   "velocity" | "traction" | "pressure" | "body_force", ...
    [output]       every, vtk, checkpoint_every, reactions, probes

Unknown keys, wrong types and out-of-range values are refused with an
:class:`~lagfsi.errors.InputError` naming the field (e.g. ``bodies[0].shape.radius``), the
value, and what is allowed. The Python API builds the same objects directly.
"""

from __future__ import annotations

import pathlib
import tomllib
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from ..core import geometry as geo
from ..errors import InputError
from ..solid import conditions as bcs
from ..solid.material import ElasticSolid
from ..solid.model import Model, ModelBuilder, SolidOptions
from . import rigid as case_rigid

PosFloat = Annotated[float, Field(gt=0, allow_inf_nan=False)]
Finite = Annotated[float, Field(allow_inf_nan=False)]
Vec = list[Finite]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=False)


# -- simulation settings ----------------------------------------------------------------------
class SimulationSpec(_Strict):
    physics: Literal["solid", "fluid", "fsi"] = "solid"  # lagfsi.case_fluid, lagfsi.case_fsi
    dim: Literal[2, 3]
    plane: Literal["strain", "stress"] = "strain"
    thickness: PosFloat = 1.0
    dx: PosFloat
    mode: Literal["static", "dynamic"] = "dynamic"
    end_time: PosFloat | None = None
    steps: Annotated[int, Field(gt=0)] | None = None
    dt: PosFloat | None = None
    safety: Annotated[float, Field(gt=0, le=0.8)] = 0.3
    tol: Annotated[float, Field(gt=0, lt=1)] = 1e-8
    max_iter: Annotated[int, Field(gt=0)] = 200_000


class SolidSpec(_Strict):
    model: Literal["correspondence", "pair_bond"] = "correspondence"
    strain: Literal["svk", "linear"] = "svk"
    horizon_dx: Annotated[float, Field(gt=1, le=4)] = 1.99
    hourglass: Annotated[float, Field(ge=0, allow_inf_nan=False)] = 0.5
    contact_stiffness: PosFloat = 1.0
    viscosity: Annotated[float, Field(ge=0, le=0.25, allow_inf_nan=False)] = 0.0


class ElasticSpec(_Strict):
    kind: Literal["elastic"] = "elastic"
    E: PosFloat
    nu: Annotated[float, Field(gt=-1, lt=0.5)]
    rho: PosFloat


# -- shapes -------------------------------------------------------------------------------
class BoxShape(_Strict):
    type: Literal["box"]
    lower: Vec | None = None
    upper: Vec | None = None
    counts: list[Annotated[int, Field(ge=1)]] | None = None
    origin: Vec | None = None


class DiskShape(_Strict):
    type: Literal["disk", "sphere"]
    centre: Vec
    radius: PosFloat


class AnnulusShape(_Strict):
    type: Literal["annulus"]
    centre: Vec
    inner: Annotated[float, Field(ge=0, allow_inf_nan=False)]
    outer: PosFloat


class CylinderShape(_Strict):
    type: Literal["cylinder"]
    base: Vec
    axis: Literal[0, 1, 2]
    radius: PosFloat
    length: PosFloat


class PolygonShape(_Strict):
    type: Literal["polygon"]
    vertices: list[Vec] = Field(min_length=3)


class PointsShape(_Strict):
    type: Literal["points"]
    file: str  # CSV with one particle per row: x, y[, z] in m; relative to the case file


class UnionShape(_Strict):
    type: Literal["union"]
    parts: list[Shape] = Field(min_length=1)


class DifferenceShape(_Strict):
    type: Literal["difference"]
    base: Shape
    minus: list[Shape] = Field(min_length=1)


Shape = Annotated[
    BoxShape
    | DiskShape
    | AnnulusShape
    | CylinderShape
    | PolygonShape
    | PointsShape
    | UnionShape
    | DifferenceShape,
    Field(discriminator="type"),
]
UnionShape.model_rebuild()
DifferenceShape.model_rebuild()


class BodySpec(_Strict):
    name: str
    material: str
    shape: Shape


# -- regions and conditions ---------------------------------------------------------------
class RegionSpec(_Strict):
    name: str
    type: Literal["face", "box", "slab", "all"]
    body: str | None = None
    axis: Literal[0, 1, 2] | None = None
    side: Literal["min", "max"] | None = None
    depth: Annotated[int, Field(ge=1)] = 1
    lower: Vec | None = None
    upper: Vec | None = None
    lo: Finite | None = None
    hi: Finite | None = None
    invert: bool = False  # select the complement (within ``body`` if given)


Component = Finite | Literal["free"]


class ConditionSpec(_Strict):
    type: Literal[
        "fixed",
        "roller",
        "displacement",
        "affine_displacement",
        "velocity",
        "traction",
        "pressure",
        "body_force",
    ]
    region: str | None = None
    value: list[Component] | Finite | None = None
    axis: Literal[0, 1, 2] | None = None
    gradient: list[Vec] | None = None
    origin: Vec | None = None
    components: list[Literal[0, 1, 2]] | None = None
    ramp_time: Annotated[float, Field(ge=0, allow_inf_nan=False)] = 0.0
    traction: Vec | None = None
    pressure: Finite | None = None
    normal: Vec | None = None
    total_area: PosFloat | None = None
    acceleration: Vec | None = None
    body: str | None = None


class ProbeSpec(_Strict):
    name: str
    point: Vec  # the particle nearest to this reference point [m] is followed


class OutputSpec(_Strict):
    every: Annotated[int, Field(ge=0)] = 0  # steps between VTK frames (0: the final state only)
    vtk: bool = True
    checkpoint_every: Annotated[int, Field(ge=0)] = 0
    reactions: list[str] = []
    probes: list[ProbeSpec] = []


class CaseSpec(_Strict):
    simulation: SimulationSpec
    solid: SolidSpec = SolidSpec()
    materials: dict[str, ElasticSpec]
    bodies: list[BodySpec] = Field(min_length=1)
    rigid_bodies: list[case_rigid.RigidBodySpec] = []  # lagfsi.case_rigid
    regions: list[RegionSpec] = []
    conditions: list[ConditionSpec] = []
    output: OutputSpec = OutputSpec()

    @field_validator("materials")
    @classmethod
    def _some_material(cls, v: dict) -> dict:
        if not v:
            raise ValueError("at least one material")
        return v


# -- loading ------------------------------------------------------------------------------
def _loc(loc: tuple) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        elif part in (
            "box",
            "disk",
            "sphere",
            "annulus",
            "cylinder",
            "polygon",
            "points",
            "union",
            "difference",
        ) and out.endswith("shape"):
            continue  # the discriminator tag pydantic adds to the path
        else:
            out += ("." if out else "") + str(part)
    return out


def _input_error(exc: ValidationError, prefix: str = "case") -> InputError:
    errors = exc.errors()
    err = errors[0]
    more = f" ({len(errors) - 1} more problem(s) after this one)" if len(errors) > 1 else ""
    field = f"{prefix}.{_loc(err['loc'])}" if err["loc"] else prefix
    value = err.get("input")
    if err["type"] == "extra_forbidden":
        return InputError(
            field, value, "no such key here (check the spelling; see lagfsi/case.py)" + more
        )
    if err["type"] == "missing":
        return InputError(field, None, "a value: this key is required" + more)
    msg = err["msg"].removeprefix("Input should be ").removeprefix("Value error, ")
    return InputError(field, value, msg + more)


class Case:
    """A checked case: ``spec`` (the schema object) and ``folder`` (for relative paths)."""

    def __init__(
        self, spec: CaseSpec, folder: pathlib.Path, text: str = "", name: str = "case"
    ) -> None:
        self.spec = spec
        self.folder = folder
        self.text = text
        self.name = name

    physics = "solid"

    @classmethod
    def from_dict(cls, data: dict[str, Any], folder: str | pathlib.Path = ".") -> Case:
        sim = data.get("simulation") if isinstance(data, dict) else None
        if cls is Case and isinstance(sim, dict) and sim.get("physics") == "fluid":
            from .fluid import FluidCase

            return FluidCase.from_dict(data, folder)
        if cls is Case and isinstance(sim, dict) and sim.get("physics") == "fsi":
            from .fsi import FSICase

            return FSICase.from_dict(data, folder)
        try:
            spec = CaseSpec.model_validate(data)
        except ValidationError as exc:
            raise _input_error(exc) from None
        return cls(spec, pathlib.Path(folder))

    @classmethod
    def load(cls, path: str | pathlib.Path) -> Case:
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

    # -- building ---------------------------------------------------------------------------
    def builder(self) -> ModelBuilder:
        s = self.spec.simulation
        b = ModelBuilder(s.dim, s.dx, plane=s.plane, thickness=s.thickness)
        mats = {
            n: ElasticSolid(E=m.E, nu=m.nu, rho=m.rho, name=n)
            for n, m in self.spec.materials.items()
        }
        for k, body in enumerate(self.spec.bodies):
            if body.material not in mats:
                raise InputError(
                    f"case.bodies[{k}].material", body.material, f"one of {sorted(mats)}"
                )
            field = f"case.bodies[{k}].shape"
            if isinstance(body.shape, PointsShape):
                b.add_points(body.name, self._points(body.shape, field, s.dim), mats[body.material])
            else:
                b.add_body(
                    body.name, self._shape(body.shape, field, s.dim, s.dx), mats[body.material]
                )
        regions = {r.name: self._region(r, k, s.dim, s.dx) for k, r in enumerate(self.spec.regions)}
        for name in self.spec.output.reactions:
            if name not in regions:
                raise InputError(
                    "case.output.reactions", name, f"one of the regions {sorted(regions)}"
                )
        for r in regions.values():
            b.add_region(r)
        for k, c in enumerate(self.spec.conditions):
            b.add(self._condition(c, k, regions, s.dim))
        case_rigid.add_rigid_bodies(b, self.spec.rigid_bodies)
        return b

    def build(self) -> Model:
        """The Model this case describes."""
        return self.builder().build(SolidOptions(**self.spec.solid.model_dump()))

    def _points(self, shape: PointsShape, field: str, dim: int) -> np.ndarray:
        path = self.folder / shape.file
        try:
            pts = np.loadtxt(path, delimiter=",", ndmin=2, comments="#")
        except (OSError, ValueError) as exc:
            raise InputError(
                f"{field}.file", shape.file, f"a CSV file of x, y[, z] rows in m ({exc})"
            ) from None
        if pts.shape[1] != dim:
            raise InputError(
                f"{field}.file", shape.file, f"{dim} columns (x, y{', z' if dim == 3 else ''})"
            )
        return pts

    def _shape(self, shape, field: str, dim: int, dx: float):
        def vec(name, v):
            if v is None or len(v) != dim:
                raise InputError(f"{field}.{name}", v, f"{dim} coordinates in m")
            return tuple(v)

        if isinstance(shape, BoxShape):
            if shape.counts is not None:
                if shape.lower is not None or shape.upper is not None:
                    raise InputError(
                        f"{field}",
                        "counts with lower/upper",
                        "either counts (+ origin) or lower and upper",
                    )
                if len(shape.counts) != dim:
                    raise InputError(f"{field}.counts", shape.counts, f"{dim} integers >= 1")
                origin = vec("origin", shape.origin) if shape.origin is not None else None
                return geo.Box.from_counts(shape.counts, dx, origin)
            return geo.Box(vec("lower", shape.lower), vec("upper", shape.upper))
        if isinstance(shape, DiskShape):
            return geo.Disk(vec("centre", shape.centre), shape.radius)
        if isinstance(shape, AnnulusShape):
            if shape.inner >= shape.outer:
                raise InputError(
                    f"{field}.inner", shape.inner, f"a radius below outer = {shape.outer}"
                )
            return geo.Annulus(vec("centre", shape.centre), shape.inner, shape.outer)
        if isinstance(shape, CylinderShape):
            if dim != 3:
                raise InputError(
                    f"{field}.type", "cylinder", "a 3-D shape only in a 3-D case (use disk in 2-D)"
                )
            return geo.Cylinder(vec("base", shape.base), shape.axis, shape.radius, shape.length)
        if isinstance(shape, PolygonShape):
            if dim != 2:
                raise InputError(f"{field}.type", "polygon", "a 2-D shape only in a 2-D case")
            for k, v in enumerate(shape.vertices):
                vec(f"vertices[{k}]", v)
            return geo.Polygon([tuple(v) for v in shape.vertices])
        if isinstance(shape, UnionShape):
            return geo.Union(
                [self._shape(p, f"{field}.parts[{k}]", dim, dx) for k, p in enumerate(shape.parts)]
            )
        return geo.Difference(
            self._shape(shape.base, f"{field}.base", dim, dx),
            [self._shape(p, f"{field}.minus[{k}]", dim, dx) for k, p in enumerate(shape.minus)],
        )

    def _region(self, r: RegionSpec, k: int, dim: int, dx: float) -> geo.Region:
        region = self._plain_region(r, k, dim, dx)
        if not r.invert:
            return region
        return geo.Region(r.name, lambda X, p=region.predicate: ~np.asarray(p(X), bool), r.body)

    def _plain_region(self, r: RegionSpec, k: int, dim: int, dx: float) -> geo.Region:
        field = f"case.regions[{k}]"

        def need(name):
            v = getattr(r, name)
            if v is None:
                raise InputError(
                    f"{field}.{name}", None, f"a value for a region of type {r.type!r}"
                )
            return v

        if r.type == "face":
            return geo.face_region(r.name, need("axis"), need("side"), r.depth, dx, r.body)
        if r.type == "box":
            lo, hi = need("lower"), need("upper")
            if len(lo) != dim or len(hi) != dim:
                raise InputError(f"{field}.lower/upper", (lo, hi), f"{dim} coordinates each, in m")
            return geo.box_region(r.name, lo, hi, r.body)
        if r.type == "slab":
            return geo.slab_region(r.name, need("axis"), need("lo"), need("hi"), r.body)
        return geo.all_region(r.name, r.body)

    def _condition(self, c: ConditionSpec, k: int, regions: dict, dim: int):
        field = f"case.conditions[{k}]"

        def region():
            if c.region is None:
                raise InputError(
                    f"{field}.region", None, f"the name of a region for a {c.type!r} condition"
                )
            if c.region not in regions:
                raise InputError(
                    f"{field}.region", c.region, f"one of the regions {sorted(regions)}"
                )
            return regions[c.region]

        def vector(name, length=dim):
            v = getattr(c, name)
            if v is None or isinstance(v, (int, float)) or len(v) != length:
                raise InputError(f"{field}.{name}", v, f"a list of {length} numbers")
            return v

        if c.type == "fixed":
            return bcs.fixed(region(), dim)
        if c.type == "roller":
            if c.axis is None or c.axis >= dim:
                raise InputError(f"{field}.axis", c.axis, f"the prescribed axis, 0..{dim - 1}")
            value = 0.0 if c.value is None else c.value
            if not isinstance(value, (int, float)):
                raise InputError(
                    f"{field}.value", value, "one number: the displacement along axis, in m"
                )
            return bcs.roller(region(), c.axis, dim, float(value), c.ramp_time)
        if c.type in ("displacement", "velocity"):
            vals = vector("value")
            comps = tuple(None if v == "free" else float(v) for v in vals)
            if c.type == "velocity":
                return bcs.Velocity(region(), comps)
            return bcs.Displacement(region(), comps, ramp_time=c.ramp_time)
        if c.type == "affine_displacement":
            grad = np.asarray(vector("gradient"), float)
            if grad.shape != (dim, dim):
                raise InputError(
                    f"{field}.gradient", c.gradient, f"a {dim} x {dim} matrix (du_i/dX_j)"
                )
            origin = np.asarray(c.origin if c.origin is not None else [0.0] * dim, float)
            if origin.shape != (dim,):
                raise InputError(f"{field}.origin", c.origin, f"{dim} coordinates in m")
            return bcs.Displacement(
                region(),
                lambda X, g=grad, o=origin: (X - o) @ g.T,
                components=c.components,
                ramp_time=c.ramp_time,
            )
        if c.type == "traction":
            return bcs.Traction(region(), vector("traction"), c.total_area)
        if c.type == "pressure":
            if c.pressure is None:
                raise InputError(f"{field}.pressure", None, "a pressure in Pa")
            normal = vector("normal") if c.normal is not None else None
            return bcs.Pressure(region(), c.pressure, c.total_area, normal)
        return bcs.BodyForce(vector("acceleration"), c.body)


CASES_DIR = pathlib.Path(__file__).resolve().parents[1] / "validation" / "cases"


def builtin_case_dict(name: str) -> dict[str, Any]:
    """The parsed TOML of a built-in case file ``cases/NAME.toml`` (for the validation code)."""
    path = CASES_DIR / f"{name}.toml"
    if not path.is_file():
        raise InputError(
            "built-in case", name, f"a case file in {CASES_DIR} (run from a source checkout)"
        )
    return tomllib.loads(path.read_text())
