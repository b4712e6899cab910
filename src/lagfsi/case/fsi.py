"""Coupled (fluid–structure) case files: TOML -> checked tables -> a
:class:`~lagfsi.fsi.CoupledSimulation`.

A coupled case file says ``physics = "fsi"`` in ``[simulation]``. It holds a solid case's
tables and a fluid case's tables side by side, with a few shared keys (SI units; see
``src/lagfsi/validation/cases/vessel.toml`` and ``docs/case-files.md``): ``[simulation]``
(one dx for both; steps are fluid steps), ``[coupling]`` (:class:`~lagfsi.fsi.CouplingOptions`;
its ``container`` a shape table), ``[solid]``, ``[materials.NAME]``, ``[[bodies]]``,
``[[regions]]``, ``[[conditions]]`` as in a solid case, ``[liquid]``, ``[fluid]``,
``[[fluid_bodies]]``, ``[[walls]]``, ``[tank]`` as in a fluid case, and ``[output]``.
"""

from __future__ import annotations

import dataclasses
import math
import pathlib
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal

from ..core import NON_NEGATIVE, POSITIVE, Options, Range, Shape, option
from ..fsi import CoupledSimulation, CouplingOptions
from ..solid import ElasticSolid
from .fluid import FluidCase, FluidCaseSpec, FluidSimulationSpec, FluidTables
from .schema import Case, OutputSpec, ProbeSpec, Vec, exactly_one_end, shape_converter
from .solid import SolidCase, SolidCaseSpec, SolidSimulationSpec, SolidTables, read_material


@dataclass(frozen=True, kw_only=True)
class FSISimulationSpec(Options):
    """The ``[simulation]`` table of a coupled case."""

    physics: Literal["fsi"] = option(doc="the kind of case")
    dim: Literal[2, 3] = option(doc="2 or 3 dimensions")
    dx: float = option(doc="particle spacing of the fluid and the solid alike", unit="m",
                       range=POSITIVE)  # fmt: skip
    plane: Literal["strain", "stress"] = option("strain", "2-D: plane strain or plane stress")
    thickness: float = option(1.0, "2-D: the solid's depth", unit="m", range=POSITIVE)
    end_time: float | None = option(None, "time to run to", unit="s", range=POSITIVE)
    steps: int | None = option(None, "fluid steps to run", range=Range(1, None))
    dt: float | None = option(
        None, "a fixed fluid step (none: the fluid's limits at the start)", unit="s",
        range=POSITIVE,
    )  # fmt: skip
    damping: float = option(0.0, "a drag on fluid and solid, for runs to equilibrium",
                            unit="1/s", range=NON_NEGATIVE)  # fmt: skip
    gravity: Vec | None = option(None, "gravity on the fluid", unit="m/s^2")

    def check(self) -> None:
        exactly_one_end(self)


@dataclass(frozen=True, kw_only=True)
class FSIOutputSpec(OutputSpec):
    """The ``[output]`` table of a coupled case (frame cadences count fluid steps)."""

    walls: bool = option(True, "write the fixed walls into the fluid frames too")
    probes: list[ProbeSpec] = option(
        factory=list, doc="solid particles whose displacement [m] series.csv records"
    )


@dataclass(frozen=True, kw_only=True)
class FSICaseSpec(SolidTables, FluidTables):
    """A coupled case file: the solid's tables and the fluid's side by side, and these."""

    simulation: FSISimulationSpec = option(doc="the run")
    coupling: CouplingOptions = option(factory=CouplingOptions, doc="the coupling")
    output: FSIOutputSpec = option(factory=FSIOutputSpec, doc="what the run writes")

    def check(self) -> None:
        SolidTables.check(self)
        FluidTables.check(self)


class FSICase(Case):
    """A checked coupled case: its solid part (:class:`~lagfsi.case.solid.SolidCase`) and its
    fluid part (:class:`~lagfsi.case.fluid.FluidCase`); :meth:`build` makes the run."""

    physics = "fsi"
    SPEC = FSICaseSpec

    def __init__(self, spec: FSICaseSpec, data: dict, folder: pathlib.Path, text: str = "",
                 name: str = "case") -> None:  # fmt: skip
        super().__init__(spec, data, folder, text, name)
        s = spec.simulation
        solid = SolidCaseSpec(
            simulation=SolidSimulationSpec(dim=s.dim, dx=s.dx, plane=s.plane,
                                           thickness=s.thickness, steps=1),
            **{f.name: getattr(spec, f.name) for f in dataclasses.fields(SolidTables)},
        )  # fmt: skip
        fluid = FluidCaseSpec(
            simulation=FluidSimulationSpec(physics="fluid", dim=s.dim, dx=s.dx, steps=1,
                                           gravity=s.gravity),
            **{f.name: getattr(spec, f.name) for f in dataclasses.fields(FluidTables)},
        )  # fmt: skip
        self.solid_case = SolidCase(solid, data, folder)
        self.fluid_case = FluidCase(fluid, data, folder)

    @classmethod
    def converters(cls, data: dict, folder: pathlib.Path) -> dict[type, Callable]:
        sim: Any = data.get("simulation", {})
        dim = sim.get("dim", 2) if isinstance(sim, dict) else 2
        dx = sim.get("dx", 1.0) if isinstance(sim, dict) else 1.0
        return {ElasticSolid: read_material, Shape: shape_converter(dim, dx)}

    def build(self, log: Callable[[str], None] | None = None) -> CoupledSimulation:
        """The :class:`~lagfsi.fsi.CoupledSimulation` this case describes."""
        solid = self.solid_case.build()
        fluid = self.fluid_case.build(coupled=True)
        return CoupledSimulation(
            solid, fluid, self.spec.coupling, dt=self.spec.simulation.dt, log=log
        )

    simulation = build

    def steps(self, dt: float) -> int:
        """Fluid steps of the run [-] for the fluid step ``dt`` [s]."""
        s = self.spec.simulation
        if s.steps is not None:
            return s.steps
        n = round(s.end_time / dt)
        return (
            n if abs(n * dt - s.end_time) <= 1e-9 * s.end_time else math.floor(s.end_time / dt) + 1
        )
