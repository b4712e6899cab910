"""Coupled (fluid–structure) case files: TOML -> schema-checked configuration -> a
:class:`~lagfsi.fsi.CoupledSimulation`.

A coupled case file says ``physics = "fsi"`` in ``[simulation]``; :meth:`lagfsi.case.Case.
from_dict` hands it to :class:`FSICase`. It holds a solid case's tables and a fluid case's
tables side by side, with a few shared keys (SI units; see ``cases/vessel.toml``)::

    [simulation]    physics = "fsi", dim, dx [m] (one spacing for both), plane, thickness [m]
                    (2-D), end_time [s] or steps (fluid steps), dt [s] (a fixed fluid step;
                    default the fluid's limits at the start), damping [1/s] (a drag on both,
                    for runs to equilibrium), gravity [m/s^2] (dim,) on the fluid
    [coupling]      method = "wall" | "repulsive", substeps, solid_safety, wall_acceleration
                    = "solid" | "none", container (a shape the fluid must stay inside)
    [solid], [materials.NAME], [[bodies]], [[regions]], [[conditions]]   as in a solid case
    [liquid], [fluid], [[fluid_bodies]], [[walls]], [tank]                as in a fluid case;
                    a fluid body may give ``pressure`` [Pa] (a uniform initial gauge pressure)
                    and ``mass_at`` = "reference" | "initial"
    [output]        every (fluid steps between VTK frames; 0: the first and last state only),
                    vtk (write frames), walls (write the fixed walls into the fluid frames),
                    probes = [{name, point}]: the solid particle nearest each reference point
                    [m], its displacement in series.csv

Errors name the field as in the solid and fluid case files (``case.bodies[0].shape``,
``case.liquid.K``, ``case.coupling.method``).
"""

from __future__ import annotations

import pathlib
from typing import Annotated, Any, Literal

from pydantic import Field, ValidationError, model_validator

from ..errors import InputError
from .solid import Case, PosFloat, ProbeSpec, Shape, Vec, _input_error, _Strict

NonNeg = Annotated[float, Field(ge=0, allow_inf_nan=False)]


class FSISimulationSpec(_Strict):
    physics: Literal["fsi"]
    dim: Literal[2, 3]
    dx: PosFloat
    plane: Literal["strain", "stress"] = "strain"
    thickness: PosFloat = 1.0
    end_time: PosFloat | None = None
    steps: Annotated[int, Field(gt=0)] | None = None
    dt: PosFloat | None = None
    damping: NonNeg = 0.0
    gravity: Vec | None = None

    @model_validator(mode="after")
    def _one_end(self) -> FSISimulationSpec:
        if (self.end_time is None) == (self.steps is None):
            raise ValueError("exactly one of end_time [s] or steps")
        return self


class CouplingSpec(_Strict):
    """The keys of :class:`lagfsi.coupling.CouplingOptions`."""

    method: Literal["wall", "repulsive"] = "wall"
    substeps: Annotated[int, Field(ge=1)] | None = None
    solid_safety: Annotated[float, Field(gt=0, le=0.8)] = 0.3
    wall_acceleration: Literal["solid", "none"] = "solid"
    container: Shape | None = None


class FSIOutputSpec(_Strict):
    every: Annotated[int, Field(ge=0)] = 0
    vtk: bool = True
    walls: bool = True
    probes: list[ProbeSpec] = []  # solid particles (nearest to each reference point) followed


class FSICaseSpec(_Strict):
    simulation: FSISimulationSpec
    coupling: CouplingSpec = CouplingSpec()
    # the solid's and the fluid's tables, checked by their own schemas (lagfsi.case,
    # lagfsi.case_fluid) when the case is built
    solid: dict[str, Any] = {}
    materials: dict[str, Any]
    bodies: list[Any] = Field(min_length=1)
    regions: list[Any] = []
    conditions: list[Any] = []
    liquid: dict[str, Any]
    fluid: dict[str, Any] = {}
    fluid_bodies: list[Any] = Field(min_length=1)
    walls: list[Any] = []
    tank: dict[str, Any] | None = None
    output: FSIOutputSpec = FSIOutputSpec()


class FSICase(Case):
    """A checked coupled case: ``spec`` (FSICaseSpec), its solid and fluid parts as a
    :class:`~lagfsi.case.Case` and a :class:`~lagfsi.case_fluid.FluidCase`; :meth:`build`."""

    physics = "fsi"

    def __init__(self, spec: FSICaseSpec, folder: pathlib.Path, text: str = "", name: str = "case"):
        super().__init__(spec, folder, text, name)
        from .fluid import FluidCase

        s = spec.simulation
        solid = {
            "simulation": {"dim": s.dim, "dx": s.dx, "plane": s.plane, "thickness": s.thickness,
                           "mode": "dynamic", "steps": 1},
            "solid": spec.solid, "materials": spec.materials, "bodies": spec.bodies,
            "regions": spec.regions, "conditions": spec.conditions,
        }  # fmt: skip
        fluid: dict[str, Any] = {
            "simulation": {"physics": "fluid", "dim": s.dim, "dx": s.dx, "steps": 1},
            "liquid": spec.liquid, "fluid": spec.fluid, "fluid_bodies": spec.fluid_bodies,
            "walls": spec.walls,
        }  # fmt: skip
        if s.gravity is not None:
            fluid["simulation"]["gravity"] = s.gravity
        if spec.tank is not None:
            fluid["tank"] = spec.tank
        self.solid_case = Case.from_dict(solid, folder)
        self.fluid_case = FluidCase.from_dict(fluid, folder)

    @classmethod
    def from_dict(cls, data: dict[str, Any], folder: str | pathlib.Path = ".") -> FSICase:
        try:
            spec = FSICaseSpec.model_validate(data)
        except ValidationError as exc:
            raise _input_error(exc) from None
        return cls(spec, pathlib.Path(folder))

    def options(self):
        from ..fsi.coupling import CouplingOptions

        c = self.spec.coupling
        s = self.spec.simulation
        container = None
        if c.container is not None:
            container = self._shape(c.container, "case.coupling.container", s.dim, s.dx)
        return CouplingOptions(
            method=c.method, substeps=c.substeps, solid_safety=c.solid_safety,
            container=container, wall_acceleration=c.wall_acceleration,
        )  # fmt: skip

    def build(self, log=None):
        """The :class:`~lagfsi.fsi.CoupledSimulation` this case describes."""
        from ..fsi.simulation import CoupledSimulation

        solid = self.solid_case.build()
        fluid = self.fluid_case.build()
        return CoupledSimulation(solid, fluid, self.options(), dt=self.spec.simulation.dt, log=log)

    def steps(self, dt: float) -> int:
        """Fluid steps of the run [-] for the fluid step ``dt`` [s]."""
        s = self.spec.simulation
        if s.steps is not None:
            return s.steps
        n = round(s.end_time / dt)
        return n if abs(n * dt - s.end_time) <= 1e-9 * s.end_time else int(s.end_time / dt) + 1


def check_no_restart(restart: str | None) -> None:
    """Coupled runs do not write checkpoints yet: refuse ``--restart`` for them."""
    if restart is not None:
        raise InputError(
            "restart", restart, "no restart for a coupled (fsi) case: it writes no checkpoint yet"
        )
