"""Fluid case files: TOML -> checked tables -> a WCSPH :class:`~lagfsi.fluid.FluidModel`.

A fluid case file says ``physics = "fluid"`` in its ``[simulation]`` table. Tables (SI units;
see ``src/lagfsi/validation/cases/hydrostatic.toml``, ``dambreak.toml``, ``poiseuille.toml``
and the generated reference ``docs/case-files.md``): ``[simulation]``, ``[liquid]``
(:class:`~lagfsi.fluid.Fluid`), ``[fluid]`` (:class:`~lagfsi.fluid.FluidOptions`),
``[[fluid_bodies]]``, ``[[walls]]``, ``[tank]``, ``[periodic]``, ``[[inflow]]``,
``[[outflow]]`` (open boundaries, :mod:`lagfsi.fluid.open_boundary`; see
``poiseuille_open.toml``), ``[output]``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np

from ..core import NON_NEGATIVE, POSITIVE, Options, Range, option
from ..errors import InputError
from ..fluid import Fluid, FluidBuilder, FluidModel, FluidOptions, FluidSimulation
from .fields import Expression, evaluate, interpolate, read_field_csv
from .schema import (
    Case,
    OutputSpec,
    PointsShape,
    ShapeSpec,
    Vec,
    build_shape,
    exactly_one_end,
    vector,
)

AXES = ("x", "y", "z")


@dataclass(frozen=True, kw_only=True)
class FluidSimulationSpec(Options):
    """The ``[simulation]`` table of a fluid case."""

    physics: Literal["fluid"] = option(doc="the kind of case")
    dim: Literal[2, 3] = option(doc="2 or 3 dimensions")
    dx: float = option(doc="particle spacing", unit="m", range=POSITIVE)
    end_time: float | None = option(None, "time to run to", unit="s", range=POSITIVE)
    steps: int | None = option(None, "steps to run", range=Range(1, None))
    dt: float | None = option(
        None, "a fixed time step (none: adaptive, the minimum of the limits)", unit="s",
        range=POSITIVE,
    )  # fmt: skip
    gravity: Vec | None = option(None, "gravity (dim components)", unit="m/s^2")
    damping: float = option(
        0.0, "an artificial drag until damping_time, for settling", unit="1/s", range=NON_NEGATIVE
    )
    damping_time: float | None = option(None, "when the drag is released", unit="s",
                                        range=POSITIVE)  # fmt: skip

    def check(self) -> None:
        exactly_one_end(self)
        if self.damping > 0 and self.damping_time is None:
            raise InputError(
                f"{self.table}.damping_time", None,
                "damping_time [s] with damping: the time the drag is released",
            )  # fmt: skip
        if None not in (self.damping_time, self.end_time) and self.damping_time > self.end_time:
            raise InputError(f"{self.table}.damping_time", self.damping_time, "<= end_time")


@dataclass(frozen=True, kw_only=True)
class FluidBodySpec(Options):
    """A ``[[fluid_bodies]]`` table: water filling a shape."""

    shape: ShapeSpec = option(doc="the shape the particles fill (a table with a type)")
    velocity: Vec | None = option(None, "initial velocity", unit="m/s")
    velocity_field: list[str] | None = option(
        None,
        "initial velocity field: one expression of x, y, z [m] per component, e.g. "
        "['sin(2*pi*x)*cos(2*pi*y)', '-cos(2*pi*x)*sin(2*pi*y)'] (lagfsi.case.fields)",
        unit="m/s",
    )
    velocity_csv: str | None = option(
        None,
        "initial velocity field from a CSV file, rows x, y[, z], vx, vy[, vz], interpolated "
        "linearly at the particles (nearest outside the points); relative to the case file",
    )
    hydrostatic_surface: float | None = option(
        None, "start at p = rho0 |g| (surface - y), y the last axis (gravity's)", unit="m"
    )
    pressure: float | None = option(None, "a uniform initial gauge pressure", unit="Pa")
    mass_at: Literal["reference", "initial"] = option(
        "reference",
        "particle masses: rho0 dx^dim ('reference') or rho_init dx^dim ('initial': filled at p)",
    )
    mass_rate: float = option(
        0.0,
        "water pumped into the body: each particle's mass and density grow at the same rate, "
        "shared in proportion to its mass, so the total grows as M0 + mass_rate t (raises the "
        "pressure of water in a closed space; lagfsi.fluid.step.pump); per unit thickness in 2-D",
        unit="kg/s",
        range=NON_NEGATIVE,
    )
    pump_until: float | None = option(
        None, "the time the pump (mass_rate) stops (none: it runs the whole run)", unit="s",
        range=POSITIVE,
    )  # fmt: skip

    def check(self) -> None:
        if self.pressure is not None and self.hydrostatic_surface is not None:
            raise InputError(
                f"{self.table}.pressure",
                self.pressure,
                "pressure [Pa] or hydrostatic_surface [m], not both",
            )
        given = [k for k in ("velocity", "velocity_field", "velocity_csv") if getattr(self, k)]
        if len(given) > 1:
            raise InputError(f"{self.table}.{given[1]}", getattr(self, given[1]),
                             f"one of velocity, velocity_field, velocity_csv (also {given[0]})")  # fmt: skip


@dataclass(frozen=True, kw_only=True)
class WallSpec(Options):
    """A ``[[walls]]`` table: fixed wall particles filling a shape."""

    name: str = option(doc="the wall's name")
    shape: ShapeSpec = option(doc="the shape the wall particles fill (a table with a type)")
    velocity: Vec | None = option(None, "a wall velocity (for the viscous terms)", unit="m/s")


@dataclass(frozen=True, kw_only=True)
class TankSpec(Options):
    """The ``[tank]`` table: walls around a box (FluidBuilder.add_tank)."""

    lower: Vec = option(doc="inner lower corner", unit="m")
    upper: Vec = option(doc="inner upper corner", unit="m")
    layers: int | None = option(None, "wall layers (default: enough for the kernel's support)",
                                range=Range(1, None))  # fmt: skip
    top: bool = option(False, "close the tank with a lid")


@dataclass(frozen=True, kw_only=True)
class PeriodicSpec(Options):
    """The ``[periodic]`` table: periodic axes, each [lower, upper]."""

    x: Vec | None = option(None, "[lower, upper] along x", unit="m")
    y: Vec | None = option(None, "[lower, upper] along y", unit="m")
    z: Vec | None = option(None, "[lower, upper] along z", unit="m")


@dataclass(frozen=True, kw_only=True)
class InflowSpec(Options):
    """An ``[[inflow]]`` table: a buffer where the flow enters at a prescribed velocity."""

    name: str = option(doc="the inflow's name (in the series and frames)")
    lower: Vec = option(doc="the buffer box's lower corner", unit="m")
    upper: Vec = option(
        doc="its upper corner; the box is a whole number of dx deep along direction, at least "
        "2h + skin h / 2", unit="m",
    )  # fmt: skip
    direction: str = option(doc="the flow's direction into the domain: '+x', '-x', '+y', ...")
    velocity: Vec | None = option(None, "a uniform inflow velocity", unit="m/s")
    velocity_field: list[str] | None = option(
        None,
        "the inflow velocity as one expression of x, y, z [m] and t [s] per component, e.g. "
        "['1.2*y*(0.41-y)/0.41**2*minimum(t/2,1)', '0'] (lagfsi.case.fields)",
        unit="m/s",
    )

    def check(self) -> None:
        if (self.velocity is None) == (self.velocity_field is None):
            raise InputError(f"{self.table}.velocity", self.velocity,
                             "exactly one of velocity and velocity_field")  # fmt: skip


@dataclass(frozen=True, kw_only=True)
class OutflowSpec(Options):
    """An ``[[outflow]]`` table: a buffer where the flow leaves at a prescribed pressure."""

    name: str = option(doc="the outflow's name (in the series and frames)")
    lower: Vec = option(doc="the buffer box's lower corner", unit="m")
    upper: Vec = option(doc="its upper corner (depth as an inflow's)", unit="m")
    direction: str = option(doc="the flow's direction out of the domain: '+x', '-x', ...")
    pressure: float = option(0.0, "the gauge pressure the flow leaves at", unit="Pa")
    non_reflecting: bool = option(
        False, "sound leaves instead of returning: the pressure of a plane wave leaving, about "
        "`pressure` (needs an inflow; false: the pressure prescribed, which reflects sound)",
    )  # fmt: skip


@dataclass(frozen=True, kw_only=True)
class FluidOutputSpec(OutputSpec):
    """The ``[output]`` table of a fluid case."""

    walls: bool = option(True, "write the wall particles into the frames too")


@dataclass(frozen=True, kw_only=True)
class FluidTables(Options):
    """The tables that describe a fluid: in a fluid case and, beside the solid's, in a coupled
    one."""

    liquid: Fluid = option(doc="the liquid")
    fluid_bodies: list[FluidBodySpec] = option(doc="[[fluid_bodies]] tables")
    fluid: FluidOptions = option(factory=FluidOptions, doc="the WCSPH method")
    walls: list[WallSpec] = option(factory=list, doc="[[walls]] tables")
    tank: TankSpec | None = option(None, "walls around a box")
    inflow: list[InflowSpec] = option(factory=list, doc="[[inflow]] tables: open boundaries")
    outflow: list[OutflowSpec] = option(factory=list, doc="[[outflow]] tables: open boundaries")

    def check(self) -> None:
        if not self.fluid_bodies:
            raise InputError(f"{self.table}.fluid_bodies", [], "at least one fluid body")


@dataclass(frozen=True, kw_only=True)
class FluidCaseSpec(FluidTables):
    """A fluid case file."""

    simulation: FluidSimulationSpec = option(doc="the run")
    periodic: PeriodicSpec = option(factory=PeriodicSpec, doc="periodic axes")
    output: FluidOutputSpec = option(factory=FluidOutputSpec, doc="what the run writes")


class FluidCase(Case):
    """A checked fluid case: :meth:`build` makes the FluidModel, :meth:`simulation` its run."""

    physics = "fluid"
    SPEC = FluidCaseSpec

    def builder(self) -> FluidBuilder:
        spec = self.spec
        s = spec.simulation
        dim, dx = s.dim, s.dx
        gravity = None if s.gravity is None else list(
            vector("case.simulation.gravity", s.gravity, dim, "numbers in m/s^2")
        )  # fmt: skip
        b = FluidBuilder(dim, dx, spec.liquid, gravity=gravity)
        for axis, name in enumerate(AXES):
            span = getattr(spec.periodic, name)
            if span is None:
                continue
            if axis >= dim:
                raise InputError(f"case.periodic.{name}", span, f"an axis of a {dim}-D case")
            if len(span) != 2 or not span[1] > span[0]:
                raise InputError(
                    f"case.periodic.{name}", span, "[lower, upper] in m, upper > lower"
                )
            b.set_periodic(axis, span[0], span[1])
        for k, body in enumerate(spec.fluid_bodies):
            field = f"case.fluid_bodies[{k}]"
            shape = _fluid_shape(body.shape, f"{field}.shape", dim, dx)
            velocity = None if body.velocity is None else list(
                vector(f"{field}.velocity", body.velocity, dim, "numbers")
            )  # fmt: skip
            if body.velocity_field is not None or body.velocity_csv is not None:
                velocity = self._velocity_field(body, field, dim)
            pressure = None
            if body.hydrostatic_surface is not None:
                pressure = _hydrostatic(field, body.hydrostatic_surface, b.gravity, spec.liquid)
            if body.pressure is not None:
                p0 = body.pressure
                pressure = lambda X, p0=p0: np.full(X.shape[0], p0)  # noqa: E731
            b.add_fluid(shape, velocity=velocity, pressure=pressure, mass_at=body.mass_at,
                         mass_rate=body.mass_rate, pump_until=body.pump_until or math.inf)  # fmt: skip
        for k, w in enumerate(spec.walls):
            field = f"case.walls[{k}]"
            shape = _fluid_shape(w.shape, f"{field}.shape", dim, dx)
            velocity = None if w.velocity is None else list(
                vector(f"{field}.velocity", w.velocity, dim, "numbers")
            )  # fmt: skip
            b.add_wall(w.name, shape, velocity=velocity)
        t = spec.tank
        if t is not None:
            lo = vector("case.tank.lower", t.lower, dim, "numbers")
            hi = vector("case.tank.upper", t.upper, dim, "numbers")
            if not all(h > low for low, h in zip(lo, hi, strict=True)):
                raise InputError(
                    "case.tank.upper", t.upper, f"above lower = {t.lower} on every axis"
                )
            b.add_tank(lo, hi, layers=t.layers, top=t.top)
        for k, o in enumerate(spec.inflow):
            field = f"case.inflow[{k}]"
            lo = vector(f"{field}.lower", o.lower, dim, "numbers")
            hi = vector(f"{field}.upper", o.upper, dim, "numbers")
            if o.velocity is not None:
                velocity = list(vector(f"{field}.velocity", o.velocity, dim, "numbers"))
            else:
                velocity = _inflow_field(o.velocity_field, f"{field}.velocity_field", dim)
            b.add_inflow(o.name, lo, hi, o.direction, velocity)
        for k, o in enumerate(spec.outflow):
            field = f"case.outflow[{k}]"
            lo = vector(f"{field}.lower", o.lower, dim, "numbers")
            hi = vector(f"{field}.upper", o.upper, dim, "numbers")
            b.add_outflow(o.name, lo, hi, o.direction, o.pressure, o.non_reflecting)
        return b

    def _velocity_field(self, body: FluidBodySpec, field: str, dim: int):
        """The initial velocity of a body as a function of the particle positions: its
        expressions or its CSV file's values (lagfsi.case.fields)."""
        if body.velocity_field is not None:
            exprs = body.velocity_field
            if len(exprs) != dim:
                raise InputError(
                    f"{field}.velocity_field", exprs, f"{dim} expressions, one per axis"
                )
            return lambda X: np.stack(
                [evaluate(e, X, f"{field}.velocity_field[{a}]") for a, e in enumerate(exprs)], 1
            )
        pts, vals = read_field_csv(
            self.folder / body.velocity_csv, dim, dim, f"{field}.velocity_csv"
        )
        return lambda X: interpolate(pts, vals, X)

    def build(self, coupled: bool = False) -> FluidModel:
        """The FluidModel this case describes."""
        return self.builder().build(self.spec.fluid, coupled)

    def simulation(self, log: Callable[[str], None] | None = None) -> FluidSimulation:
        """The model and its FluidSimulation with the case's time step."""
        return FluidSimulation(self.build(), dt=self.spec.simulation.dt, log=log)


def _inflow_field(exprs: list[str], field: str, dim: int):
    """An inflow's velocity(points, t) from its expressions of x, y, z and t."""
    if len(exprs) != dim:
        raise InputError(field, exprs, f"{dim} expressions, one per axis")
    parts = [Expression(e, f"{field}[{a}]", timed=True) for a, e in enumerate(exprs)]
    return lambda X, t: np.stack([e(X, t) for e in parts], 1)


def _fluid_shape(shape, field: str, dim: int, dx: float):
    if isinstance(shape, PointsShape):
        raise InputError(f"{field}.type", "points", "a geometric shape (points are for solids)")
    return build_shape(shape, field, dim, dx)


def _hydrostatic(field: str, surface: float, gravity: np.ndarray, liquid: Fluid):
    """p(X) = rho0 |g| (surface - y) above the background [Pa], y the last coordinate; the
    builder turns it into the density by the inverse EOS."""
    up = gravity.size - 1
    g = -float(gravity[up])
    if not g > 0 or np.any(gravity[:up] != 0):
        raise InputError(
            f"{field}.hydrostatic_surface",
            surface,
            f"gravity along -axis {up} only (simulation.gravity = {gravity.tolist()})",
        )
    rho0 = liquid.rho0
    return lambda X: rho0 * g * (surface - X[:, up])
