"""A coupled case's run: its simulation, series (mean water pressure, kinetic energy, total
momentum, largest solid displacement, probe displacements; per metre of depth in 2-D; with a
container the fluid particles outside it; with a breakable material the crack columns and
``broken_bonds.csv`` as a solid case's) and frames (``solid.pvd`` as a solid case's,
``fluid.pvd`` as a fluid case's)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ..io import VtkSeries
from .common import PhysicsRun
from .crack import CrackSeries
from .fluid import FLUID_VIEW_FIELDS, fluid_frame, fluid_view
from .solid import nearest_particles, solid_frame, solid_view, solid_view_fields


class CoupledRun(PhysicsRun):
    """A coupled case: ``steps`` (or to ``end_time``) fixed fluid steps, each with the solid's
    sub-cycle; ``damping`` [1/s] a drag on both for runs to equilibrium."""

    physics = "fsi"

    def __init__(self, case, out_dir: str, log) -> None:
        super().__init__(case, out_dir, log)
        self.sim = case.build(log=log.info)
        out = case.spec.output
        X = self.sim.solid.model.X
        self.probes = nearest_particles(
            X, out.probes, "case.output.probes", self.sim.solid.model.dx
        )
        self.columns = ["step", "time_s", "p_mean_Pa", "kinetic_energy_J", "momentum_x",
                        "momentum_y", "momentum_z", "max_solid_u_m"]  # fmt: skip
        self.columns += [f"{n}_u{'xyz'[a]}_m" for n, _ in self.probes for a in range(X.shape[1])]
        self.container = case.spec.coupling.container is not None
        if self.container:
            self.columns.append("fluid_escaped")  # outside the container, once cracked
        self.crack = CrackSeries(self.sim.solid.model, case.spec.precracks, out_dir)
        self.columns += self.crack.columns
        self.solid_vtk = VtkSeries(out_dir, "solid") if out.vtk else None
        self.fluid_vtk = VtkSeries(out_dir, "fluid") if out.vtk else None

    def total_steps(self) -> int:
        return self.case.steps(self.sim.dt)

    def goal(self) -> tuple[int | None, float | None]:
        return self.total_steps(), None

    def run(self, on_step: Callable[[Any], None], on_check: Callable[[Any], None]) -> str:
        left = max(self.total_steps() - self.sim.step, 0)
        self.sim.run(steps=left, damping=self.case.spec.simulation.damping, callback=on_step)
        return "finished"

    def row(self) -> list[float]:
        sim = self.sim
        nf = sim.fstate.n_fluid
        mom = np.zeros(3)
        mom[: sim.fluid.dim] = sim.momentum()
        u = sim.solid.state.u
        return [float(sim.step), sim.t, float(np.mean(sim.fstate.p[:nf])), sim.kinetic_energy(),
                *mom.tolist(), float(np.sqrt(np.max(np.einsum("ij,ij->i", u, u)))),
                *[float(c) for _, i in self.probes for c in u[i]],
                *([float(sim.escaped_fluid())] if self.container else []),
                *self.crack.row(sim.solid.state, sim.solid.forces.family)]  # fmt: skip

    def extra(self) -> dict[str, float | str]:
        return self.crack.extra()

    def restore_extra(self, extra: dict[str, float | str]) -> None:
        self.crack.restore_extra(extra)

    def view_fields(self) -> dict[str, tuple[str, ...]]:
        return {"solid": solid_view_fields(self.sim.solid.model), "fluid": FLUID_VIEW_FIELDS,
                "walls": ()}  # fmt: skip

    def default_view_field(self) -> str:
        return "damage" if self.sim.solid.model.breakable else "pressure"

    def view(self, field: str) -> list[tuple[str, Any, Any]]:
        s = self.sim.solid
        solid = ("solid", *solid_view(s.model, s.state, s.forces.family, field))
        return [solid, *fluid_view(self.sim.fluid, self.sim.fstate, field)]

    def frames(self) -> None:
        if self.solid_vtk is None:
            return
        sim = self.sim
        s = sim.solid.state
        self.solid_vtk.add(s.step, sim.t, *solid_frame(sim.solid.model, s, sim.solid.forces.family))
        walls = self.case.spec.output.walls
        self.fluid_vtk.add(sim.step, sim.t, *fluid_frame(sim.fluid, sim.fstate, walls))

    def keep_frames_until(self, t: float) -> None:
        if self.solid_vtk is not None:
            self.solid_vtk.keep_until(t)
            self.fluid_vtk.keep_until(t)

    def describe(self) -> dict[str, Any]:
        sim = self.sim
        return {"solid_particles": sim.solid.model.n, "fluid_particles": sim.fstate.n_fluid,
                "fluid_dt_s": sim.dt, "solid_substeps": sim.substeps,
                "steps_planned": self.total_steps()}  # fmt: skip
