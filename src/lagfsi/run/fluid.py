"""A fluid case's run: its simulation (with an optional settling drag first), series (kinetic
energy, mass, peak speed, density and pressure ranges) and frames (``particles.pvd``:
velocity, density, pressure, kind, id)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ..fluid import SURFACE_LAMBDA, FluidModel, FluidState, time_step_limits
from ..io import VtkSeries, pad3
from .common import PhysicsRun


def fluid_frame(
    model: FluidModel, state: FluidState, walls: bool = True
) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Positions [m] and fields of a frame: the fluid rows by id (the builder's order, then
    particles an inflow created), then the wall rows if ``walls`` (docs/outputs.md)."""
    f = state.fluid_fields()
    nf, nw = state.n_fluid, (model.n_wall if walls else 0)
    sl = slice(nf, nf + nw)
    fields = {
        "velocity": pad3(np.concatenate([f["v"], state.v[sl]])),
        "density": np.concatenate([f["rho"], state.rho[sl]]),
        "pressure": np.concatenate([f["p"], state.p[sl]]),
        "kind": np.concatenate([np.zeros(nf, np.int32), np.ones(nw, np.int32)]),
        "id": np.concatenate([f["id"], model.wall_of[:nw]]).astype(np.int32),
    }
    if model.open_boundaries:  # 0 the domain, k + 1 open boundary k's buffer, -1 leaving
        fields["zone"] = np.concatenate([f["zone"], np.zeros(nw, np.int8)]).astype(np.int32)
    if state.work_lam.shape == (nf,):  # with shifting: the free surface it detected
        lam = state.work_lam[np.argsort(state.ids, kind="stable")]
        fields["surface_lambda"] = np.concatenate([lam, np.ones(nw)])
        fields["free_surface"] = np.concatenate(
            [(lam < SURFACE_LAMBDA).astype(np.int32), np.zeros(nw, np.int32)]
        )
    return np.concatenate([f["x"], state.x[sl]]), fields


#: The fields a live view can show on the fluid (lagfsi.run.live.FIELDS).
FLUID_VIEW_FIELDS = ("pressure", "velocity", "density")


def fluid_view(model: FluidModel, state: FluidState, field: str) -> list[tuple[str, Any, Any]]:
    """The live view's point sets of a fluid: "fluid" (positions [m] and ``field``'s values:
    pressure [Pa], |v| [m/s] or density [kg/m^3]; None for another field) and "walls" (the
    fixed wall particles, plain; the solid's rows of a coupled run are left out)."""
    nf = state.n_fluid
    x = state.x[:nf]
    values = None
    if field == "pressure":
        values = state.p[:nf]
    elif field == "density":
        values = state.rho[:nf]
    elif field == "velocity":
        values = np.sqrt(np.einsum("ij,ij->i", state.v[:nf], state.v[:nf]))
    sets: list[tuple[str, Any, Any]] = [("fluid", x, values)]
    n_fixed = model.n_wall - model.n_solid_wall
    if n_fixed:
        sets.append(("walls", state.x[nf : nf + n_fixed], None))
    return sets


class FluidRun(PhysicsRun):
    """A fluid case: a drag ``damping`` [1/s] until ``damping_time`` [s] first (settling),
    then the free run to ``steps`` or ``end_time``."""

    physics = "fluid"
    columns = [
        "step", "time_s", "dt_s", "kinetic_energy_J", "fluid_mass_kg", "max_speed_m_s",
        "min_density_kg_m3", "max_density_kg_m3", "min_pressure_Pa", "max_pressure_Pa",
    ]  # fmt: skip

    def __init__(self, case, out_dir: str, log) -> None:
        super().__init__(case, out_dir, log)
        self.sim = case.simulation(log=log.info)
        s = case.spec.simulation
        self.phase = "drag" if s.damping > 0 else "free"
        self.vtk = VtkSeries(out_dir, "particles") if case.spec.output.vtk else None
        self.limits = time_step_limits(self.sim.model, self.sim.state)
        # with open boundaries: the net mass that has entered the domain through each [kg]
        # (negative through an outflow); fluid_mass_kg is the domain's, buffers left out
        bounds = self.sim.model.open_boundaries
        self.columns = FluidRun.columns + [f"net_mass_in_{b.name}_kg" for b in bounds]

    def goal(self) -> tuple[int | None, float | None]:
        s = self.case.spec.simulation
        return s.steps, s.end_time

    def run(self, on_step: Callable[[Any], None], on_check: Callable[[Any], None]) -> str:
        s, sim = self.case.spec.simulation, self.sim
        if self.phase == "drag":
            sim.run(t_end=s.damping_time, damping=s.damping, callback=on_step)
            self.phase = "free"
            self.log.info(f"drag of {s.damping:g} 1/s released at t = {sim.t:.6g} s")
        if s.steps is not None:
            sim.run(steps=max(s.steps - sim.step, 0), callback=on_step)
        else:
            sim.run(t_end=s.end_time, callback=on_step)
        return "finished"

    def row(self) -> list[float]:
        sim, st = self.sim, self.sim.state
        nf = st.n_fluid
        v, rho, p = st.v[:nf], st.rho[:nf], st.p[:nf]
        speed = float(np.sqrt(np.max(np.einsum("ij,ij->i", v, v), initial=0.0)))
        return [st.step, st.t, st.dt, sim.kinetic_energy(), sim.fluid_mass(), speed,
                float(rho.min()), float(rho.max()), float(p.min()), float(p.max()),
                *st.open_mass.tolist()]  # fmt: skip

    def view_fields(self) -> dict[str, tuple[str, ...]]:
        return {"fluid": FLUID_VIEW_FIELDS, "walls": ()}

    def default_view_field(self) -> str:
        return "pressure"

    def view(self, field: str) -> list[tuple[str, Any, Any]]:
        return fluid_view(self.sim.model, self.sim.state, field)

    def frames(self) -> None:
        if self.vtk is not None:
            st = self.sim.state
            walls = self.case.spec.output.walls
            self.vtk.add(st.step, st.t, *fluid_frame(self.sim.model, st, walls))

    def keep_frames_until(self, t: float) -> None:
        if self.vtk is not None:
            self.vtk.keep_until(t)

    def describe(self) -> dict[str, Any]:
        m = self.sim.model
        return {"fluid_particles": self.sim.state.n_fluid, "wall_particles": m.n_wall,
                "dt_limits_s": self.limits, "dt_s": self.sim.dt0,
                "neighbour_rebuilds": self.sim.nlist.rebuilds}  # fmt: skip

    def extra(self) -> dict[str, float | str]:
        return {"phase": self.phase}

    def restore_extra(self, extra: dict[str, float | str]) -> None:
        self.phase = str(extra.get("phase", self.phase))
