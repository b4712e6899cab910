"""A solid case's run: its simulation, series (reactions, probes, rigid-body forces; with a
breakable material the broken bonds, damage and the crack tip) and frames (``particles.pvd``:
displacement, velocity, force, stress, von Mises, body; damage with a breakable material),
and with a breakable material the broken-bond log ``broken_bonds.csv``."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from ..errors import InputError
from ..io import VtkSeries, pad3
from ..solid import (
    Model,
    State,
    damage,
    intact_family,
    reaction,
    rigid_reaction,
    stress,
    von_mises,
)
from .common import PhysicsRun
from .crack import CrackSeries


def solid_frame(
    model: Model, state: State, family=None
) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """The current positions [m] and the per-particle fields of a frame (docs/outputs.md);
    ``family``: the intact bonds if the caller holds them (else rebuilt from the state)."""
    sig = stress(model, state)
    fields = {
        "displacement": pad3(state.u),
        "velocity": pad3(state.v),
        "force": pad3(state.force),
        "stress": sig.reshape(-1, 9),
        "von_mises": von_mises(sig),
        "body": model.body_of.astype(np.int32),
        "reference_position": pad3(model.X),
    }
    if model.breakable:
        fields["damage"] = damage(model, family or intact_family(model, state))
    return state.positions(model.X), fields


def solid_view_fields(model: Model) -> tuple[str, ...]:
    """The fields a live view can show on a solid (lagfsi.run.live.FIELDS)."""
    return (("damage",) if model.breakable else ()) + ("displacement", "velocity", "von_mises")


def solid_view(model: Model, state: State, family, field: str) -> tuple[np.ndarray, Any]:
    """The solid's current positions [m] (N, dim) and ``field``'s values (N,) (None if a solid
    has no such field): damage, |u| [m], |v| [m/s] or the von Mises stress [Pa]."""
    x = state.positions(model.X)
    if field == "damage" and model.breakable:
        return x, damage(model, family)
    if field == "displacement":
        return x, np.sqrt(np.einsum("ij,ij->i", state.u, state.u))
    if field == "velocity":
        return x, np.sqrt(np.einsum("ij,ij->i", state.v, state.v))
    if field == "von_mises":
        return x, von_mises(stress(model, state))
    return x, None


#: How far [dx] a probe's point may be from the particle it follows.
PROBE_REACH = 2.0


def nearest_particles(X: np.ndarray, probes: list, field: str, dx: float) -> list[tuple[str, int]]:
    """(name, index) of the particle nearest each probe's reference point; a point farther
    than PROBE_REACH dx from every particle is refused (it would follow a far one)."""
    out = []
    for k, p in enumerate(probes):
        if len(p.point) != X.shape[1]:
            raise InputError(f"{field}[{k}].point", p.point, f"{X.shape[1]} coordinates in m")
        d2 = np.sum((X - np.asarray(p.point)) ** 2, axis=1)
        i = int(np.argmin(d2))
        if d2[i] > (PROBE_REACH * dx) ** 2:
            raise InputError(
                f"{field}[{k}].point", p.point, f"a point within {PROBE_REACH:g} dx "
                f"({PROBE_REACH * dx:g} m) of a particle (the nearest, at {X[i].tolist()}, is "
                f"{float(np.sqrt(d2[i])):.4g} m away)",
            )  # fmt: skip
        out.append((p.name, i))
    return out


class SolidRun(PhysicsRun):
    """A solid case: dynamic (velocity Verlet) or static (dynamic relaxation)."""

    physics = "solid"

    def __init__(self, case, out_dir: str, log) -> None:
        super().__init__(case, out_dir, log)
        self.sim = case.simulation(log=log.info)
        spec, m = case.spec, self.sim.model
        self.static = spec.simulation.mode == "static"
        self.initial_frame = not self.static
        self.reactions = list(spec.output.reactions)
        self.probes = nearest_particles(m.X, spec.output.probes, "case.output.probes", m.dx)
        axes = "xyz"[: m.dim]
        self.columns = ["step", "time_s"]
        self.columns += [f"reaction_{r}_{a}_N" for r in self.reactions for a in axes]
        self.columns += [f"probe_{n}_u{a}_m" for n, _ in self.probes for a in axes]
        self.rigid = [rb.name for rb in m.rigid]
        self.columns += [f"rigid_{r}_force_{a}_N" for r in self.rigid for a in axes]
        self.crack = CrackSeries(m, spec.precracks, out_dir)
        self.columns += self.crack.columns
        self.vtk = VtkSeries(out_dir, "particles") if spec.output.vtk else None
        self.info = None

    def total_steps(self) -> int:
        s = self.case.spec.simulation
        if s.steps is not None:
            return s.steps
        if s.end_time is None:
            raise InputError(
                "case.simulation", "no end_time or steps", "end_time [s] or steps for a dynamic run"
            )
        return math.ceil(s.end_time / self.sim.dt - 1e-9)

    def goal(self) -> tuple[int | None, float | None]:
        return (None, None) if self.static else (self.total_steps(), None)

    def run(self, on_step: Callable[[Any], None], on_check: Callable[[Any], None]) -> str:
        s = self.case.spec.simulation
        if self.static:
            self.info = self.sim.solve_static(
                tol=s.tol, max_iter=s.max_iter, callback=on_check, solver=s.solver,
                load_steps=s.load_steps,
            )  # fmt: skip
            return "converged" if self.info.converged else "not converged"
        self.sim.run(steps=max(self.total_steps() - self.sim.step, 0), callback=on_step)
        return "finished"

    def row(self) -> list[float]:
        m, st = self.sim.model, self.sim.state
        row: list[float] = [st.step, st.t]
        for r in self.reactions:
            row += reaction(m, st, r).tolist()
        for _, i in self.probes:
            row += st.u[i].tolist()
        for r in self.rigid:  # the force the particles exert on each rigid body
            row += rigid_reaction(m, st, r).tolist()
        return row + self.crack.row(st, self.sim.forces.family)

    def extra(self) -> dict[str, float | str]:
        return self.crack.extra()

    def restore_extra(self, extra: dict[str, float | str]) -> None:
        self.crack.restore_extra(extra)

    def view_fields(self) -> dict[str, tuple[str, ...]]:
        return {"solid": solid_view_fields(self.sim.model)}

    def default_view_field(self) -> str:
        return "damage" if self.sim.model.breakable else "von_mises"

    def view(self, field: str) -> list[tuple[str, Any, Any]]:
        sim = self.sim
        return [("solid", *solid_view(sim.model, sim.state, sim.forces.family, field))]

    def frames(self) -> None:
        if self.vtk is not None:
            st = self.sim.state
            self.vtk.add(st.step, st.t, *solid_frame(self.sim.model, st, self.sim.forces.family))

    def keep_frames_until(self, t: float) -> None:
        if self.vtk is not None:
            self.vtk.keep_until(t)

    def describe(self) -> dict[str, Any]:
        m = self.sim.model
        out: dict[str, Any] = {"particles": m.n, "bonds": int(m.bond_offsets[-1]),
                               "dt_s": self.sim.dt}  # fmt: skip
        if self.info is not None:
            out.update(iterations=self.info.iterations, residual=self.info.residual,
                       converged=self.info.converged, solver=self.info.solver)  # fmt: skip
        return out
