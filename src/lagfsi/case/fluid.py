"""Fluid case files: TOML -> schema-checked configuration -> a WCSPH FluidModel.

A fluid case file says ``physics = "fluid"`` in its ``[simulation]`` table (a solid case
omits it or says "solid"); :meth:`lagfsi.case.Case.from_dict` hands it to :class:`FluidCase`.
Its tables (SI units throughout; see ``cases/hydrostatic.toml``, ``dambreak.toml``,
``poiseuille.toml``)::

    [simulation]    physics = "fluid", dim, dx [m], end_time [s] or steps, dt [s] (fixed;
                    default adaptive), gravity [m/s^2] (dim,), damping [1/s] and
                    damping_time [s] (an artificial drag until damping_time, for settling)
    [liquid]        rho0 [kg/m^3], K [Pa] or c0 [m/s] (exactly one), nu [m^2/s],
                    eos = "linear" | "tait", gamma, p_background [Pa], name
    [fluid]         the WCSPH method, lagfsi.fluid.FluidOptions: kernel, h_dx, density, delta,
                    diffusion, viscosity, alpha, wall, wall_viscosity, lj_strength, lj_r0,
                    wall_guard, clamp_pressure, cfl, skin
    [[fluid_bodies]]  shape (the solid cases' shape schema), velocity [m/s] (dim,),
                    hydrostatic_surface [m]: start at p = rho0 |g| (surface - y), y the last axis;
                    or pressure [Pa]: a uniform initial gauge pressure; mass_at = "reference"
                    (rho0 dx^dim per particle) or "initial" (rho_init dx^dim: filled at p)
    [[walls]]       name, shape, velocity [m/s]: fixed wall particles filling the shape
    [tank]          lower, upper [m], layers, top: walls around a box (FluidBuilder.add_tank)
    [periodic]      x, y, z = [lower, upper] [m]: periodic axes
    [output]        every (steps) or every_time [s] between VTK frames (0: initial and final
                    only), vtk, walls (write the wall particles too), checkpoint_every
                    (steps between checkpoints; 0: only on Ctrl-C / SIGTERM / a blow-up)

Unknown keys, wrong types and out-of-range values are refused with an
:class:`~lagfsi.errors.InputError` naming the field (e.g. ``case.liquid.c0``). The Python API
(:class:`~lagfsi.fluid_model.FluidBuilder`) builds the same objects directly.
"""

from __future__ import annotations

import pathlib
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import Field, ValidationError, model_validator

from ..errors import InputError
from ..fluid.liquid import Fluid
from ..fluid.model import FluidBuilder, FluidModel
from ..fluid.options import FluidOptions
from .solid import Case, Finite, PointsShape, PosFloat, Shape, Vec, _input_error, _Strict

NonNeg = Annotated[float, Field(ge=0, allow_inf_nan=False)]
AXES = ("x", "y", "z")


class FluidSimulationSpec(_Strict):
    physics: Literal["fluid"]
    dim: Literal[2, 3]
    dx: PosFloat
    end_time: PosFloat | None = None
    steps: Annotated[int, Field(gt=0)] | None = None
    dt: PosFloat | None = None
    gravity: Vec | None = None
    damping: NonNeg = 0.0
    damping_time: PosFloat | None = None

    @model_validator(mode="after")
    def _one_end(self) -> FluidSimulationSpec:
        if (self.end_time is None) == (self.steps is None):
            raise ValueError("exactly one of end_time [s] or steps")
        if self.damping > 0 and self.damping_time is None:
            raise ValueError("damping_time [s] with damping: the time the drag is released")
        if self.damping_time is not None and self.end_time is not None:
            if self.damping_time > self.end_time:
                raise ValueError("damping_time <= end_time")
        return self


class LiquidSpec(_Strict):
    name: str = "fluid"
    rho0: PosFloat = 1000.0
    K: PosFloat | None = None
    c0: PosFloat | None = None
    nu: NonNeg = 0.0
    eos: Literal["linear", "tait"] = "linear"
    gamma: PosFloat = 7.0
    p_background: Finite = 0.0

    @model_validator(mode="after")
    def _k_or_c0(self) -> LiquidSpec:
        if (self.K is None) == (self.c0 is None):
            raise ValueError("exactly one of K [Pa] or c0 [m/s]")
        return self


class MethodSpec(_Strict):
    """The keys of :class:`lagfsi.fluid.FluidOptions` (its defaults when left out)."""

    kernel: Literal["wendland_c2", "cubic_spline"] = "wendland_c2"
    h_dx: Annotated[float, Field(ge=0.9, le=2.5)] = 1.5
    density: Literal["continuity", "summation"] = "continuity"
    delta: NonNeg = 0.1
    diffusion: Literal["antuono", "molteni"] = "antuono"
    viscosity: Literal["artificial", "laminar", "both"] = "artificial"
    alpha: NonNeg = 0.02
    wall: Literal["adami", "lennard_jones"] = "adami"
    wall_viscosity: Literal["no_slip", "free_slip"] = "free_slip"
    lj_strength: PosFloat | None = None
    lj_r0: PosFloat = 1.0
    wall_guard: bool = True
    clamp_pressure: bool = False
    cfl: Annotated[float, Field(gt=0, le=0.5)] = 0.25
    skin: Annotated[float, Field(ge=0, le=1)] = 0.25


class FluidBodySpec(_Strict):
    shape: Shape
    velocity: Vec | None = None
    hydrostatic_surface: Finite | None = None  # m, along the last axis (gravity's)
    pressure: Finite | None = None  # Pa, a uniform initial gauge pressure
    mass_at: Literal["reference", "initial"] = "reference"  # FluidBuilder.add_fluid

    @model_validator(mode="after")
    def _one_pressure(self) -> FluidBodySpec:
        if self.pressure is not None and self.hydrostatic_surface is not None:
            raise ValueError("pressure [Pa] or hydrostatic_surface [m], not both")
        return self


class WallSpec(_Strict):
    name: str
    shape: Shape
    velocity: Vec | None = None


class TankSpec(_Strict):
    lower: Vec
    upper: Vec
    layers: Annotated[int, Field(ge=1)] | None = None
    top: bool = False


class PeriodicSpec(_Strict):
    x: list[Finite] | None = None
    y: list[Finite] | None = None
    z: list[Finite] | None = None


class FluidOutputSpec(_Strict):
    every: Annotated[int, Field(ge=0)] = 0  # steps between VTK frames
    every_time: NonNeg = 0.0  # s between VTK frames (the first step at or past each mark)
    vtk: bool = True
    walls: bool = True
    checkpoint_every: Annotated[int, Field(ge=0)] = 0  # steps between checkpoints (0: none)

    @model_validator(mode="after")
    def _one_cadence(self) -> FluidOutputSpec:
        if self.every and self.every_time:
            raise ValueError("every (steps) or every_time (s), not both")
        return self


class FluidCaseSpec(_Strict):
    simulation: FluidSimulationSpec
    liquid: LiquidSpec
    fluid: MethodSpec = MethodSpec()
    fluid_bodies: list[FluidBodySpec] = Field(min_length=1)
    walls: list[WallSpec] = []
    tank: TankSpec | None = None
    periodic: PeriodicSpec = PeriodicSpec()
    output: FluidOutputSpec = FluidOutputSpec()


class FluidCase(Case):
    """A checked fluid case: ``spec`` (FluidCaseSpec) and ``folder``; :meth:`build` -> model."""

    physics = "fluid"

    @classmethod
    def from_dict(cls, data: dict[str, Any], folder: str | pathlib.Path = ".") -> FluidCase:
        try:
            spec = FluidCaseSpec.model_validate(data)
        except ValidationError as exc:
            raise _input_error(exc) from None
        return cls(spec, pathlib.Path(folder))

    def liquid(self) -> Fluid:
        q = self.spec.liquid
        return Fluid(
            rho0=q.rho0, K=q.K, c0=q.c0, nu=q.nu, eos=q.eos, gamma=q.gamma,
            p_background=q.p_background, name=q.name,
        )  # fmt: skip

    def options(self) -> FluidOptions:
        return FluidOptions(**self.spec.fluid.model_dump())

    def builder(self) -> FluidBuilder:
        s = self.spec.simulation
        dim, dx = s.dim, s.dx
        gravity = None
        if s.gravity is not None:
            if len(s.gravity) != dim:
                raise InputError("case.simulation.gravity", s.gravity, f"{dim} numbers in m/s^2")
            gravity = list(s.gravity)
        b = FluidBuilder(dim, dx, self.liquid(), gravity=gravity)
        for axis, name in enumerate(AXES[:dim]):
            span = getattr(self.spec.periodic, name)
            if span is None:
                continue
            if len(span) != 2 or not span[1] > span[0]:
                raise InputError(
                    f"case.periodic.{name}", span, "[lower, upper] in m, upper > lower"
                )
            b.set_periodic(axis, span[0], span[1])
        for name in AXES[dim:]:
            if getattr(self.spec.periodic, name) is not None:
                raise InputError(f"case.periodic.{name}", name, f"an axis of a {dim}-D case")
        for k, body in enumerate(self.spec.fluid_bodies):
            field = f"case.fluid_bodies[{k}]"
            shape = self._fluid_shape(body.shape, f"{field}.shape", dim, dx)
            velocity = self._vector(f"{field}.velocity", body.velocity, dim)
            pressure = None
            if body.hydrostatic_surface is not None:
                pressure = self._hydrostatic(field, body.hydrostatic_surface, b.gravity)
            if body.pressure is not None:
                p0 = body.pressure
                pressure = lambda X, p0=p0: np.full(X.shape[0], p0)  # noqa: E731
            b.add_fluid(shape, velocity=velocity, pressure=pressure, mass_at=body.mass_at)
        for k, w in enumerate(self.spec.walls):
            field = f"case.walls[{k}]"
            shape = self._fluid_shape(w.shape, f"{field}.shape", dim, dx)
            b.add_wall(w.name, shape, velocity=self._vector(f"{field}.velocity", w.velocity, dim))
        t = self.spec.tank
        if t is not None:
            lo = self._vector("case.tank.lower", t.lower, dim)
            hi = self._vector("case.tank.upper", t.upper, dim)
            if not all(h > low for low, h in zip(lo, hi, strict=True)):
                raise InputError(
                    "case.tank.upper", t.upper, f"above lower = {t.lower} on every axis"
                )
            b.add_tank(lo, hi, layers=t.layers, top=t.top)
        return b

    def build(self) -> FluidModel:
        """The FluidModel this case describes."""
        return self.builder().build(self.options())

    def _fluid_shape(self, shape, field: str, dim: int, dx: float):
        if isinstance(shape, PointsShape):
            raise InputError(f"{field}.type", "points", "a geometric shape (points are for solids)")
        return self._shape(shape, field, dim, dx)

    @staticmethod
    def _vector(field: str, v, dim: int):
        if v is None:
            return None
        if len(v) != dim:
            raise InputError(field, v, f"{dim} numbers")
        return list(v)

    def _hydrostatic(self, field: str, surface: float, gravity: np.ndarray):
        """p(X) = rho0 |g| (surface - y) above the background [Pa], y the last coordinate;
        the builder turns it into the density by the inverse EOS."""
        up = gravity.size - 1
        g = -float(gravity[up])
        if not g > 0 or np.any(gravity[:up] != 0):
            raise InputError(
                f"{field}.hydrostatic_surface",
                surface,
                f"gravity along -axis {up} only (simulation.gravity = {gravity.tolist()})",
            )
        rho0 = self.spec.liquid.rho0
        return lambda X: rho0 * g * (surface - X[:, up])
