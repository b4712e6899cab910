"""Running a coupled case file (:class:`~lagfsi.case_fsi.FSICase`) into an output folder.

Writes, atomically: ``solid.pvd`` + ``solid_*.vtu`` (the solid's particles: displacement,
velocity, stresses) and ``fluid.pvd`` + ``fluid_*.vtu`` (the water: velocity, density,
pressure; the fixed walls too if ``[output] walls``) on the ``[output] every`` cadence and at
the first and last state; ``series.csv`` (t [s], step, mean water pressure [Pa], kinetic
energy [J], total momentum [kg m/s], largest solid displacement [m], each probe's
displacement [m]; per metre of depth in 2-D) after every frame; ``run.log``; ``summary.json``. A run that goes unstable or leaks writes
its last good state and stops with the message; Ctrl-C writes the current state and marks the
summary "interrupted". Coupled runs write no checkpoint yet (no ``--restart``).
"""

from __future__ import annotations

import json
import os
import time
from functools import partial
from typing import Any

import numpy as np

from ..errors import InputError, SimulationError
from ..io.atomic import write_text_atomic
from ..io.vtk import VtkSeries, write_fluid_frame

COLUMNS = ("t_s", "step", "p_mean_Pa", "kinetic_energy_J", "momentum_x", "momentum_y",
           "momentum_z", "max_solid_u_m")  # fmt: skip


def _row(sim, probes: list[int]) -> list[float]:
    nf = sim.fluid.n_fluid
    mom = np.zeros(3)
    mom[: sim.fluid.dim] = sim.momentum()
    u = sim.solid.state.u
    return [sim.t, float(sim.fstate.step), float(np.mean(sim.fstate.p[:nf])),
            sim.kinetic_energy(), *mom.tolist(),
            float(np.sqrt(np.max(np.einsum("ij,ij->i", u, u)))),
            *[float(c) for i in probes for c in u[i]]]  # fmt: skip


def run_fsi_case(case, out_dir: str, quiet: bool = False) -> dict[str, Any]:
    """Run the coupled ``case`` into ``out_dir`` (module docstring); returns the summary."""
    from .common import _logger

    log = _logger(out_dir, quiet)
    spec = case.spec
    sim = case.build(log=log.info)
    n_steps = case.steps(sim.dt)
    out = spec.output
    solid_vtk = VtkSeries(out_dir, "solid") if out.vtk else None
    fluid_writer = partial(write_fluid_frame, walls=out.walls)
    fluid_vtk = VtkSeries(out_dir, "fluid", writer=fluid_writer) if out.vtk else None
    rows: list[list[float]] = []
    series_path = os.path.join(out_dir, "series.csv")
    X = sim.solid.model.X
    probes, columns = [], list(COLUMNS)
    for k, p in enumerate(out.probes):
        if len(p.point) != X.shape[1]:
            raise InputError(f"case.output.probes[{k}].point", p.point, f"{X.shape[1]} numbers [m]")
        probes.append(int(np.argmin(np.sum((X - np.asarray(p.point)) ** 2, axis=1))))
        columns += [f"{p.name}_u{'xyz'[a]}_m" for a in range(X.shape[1])]

    def frame() -> None:
        if solid_vtk is not None:
            solid_vtk.add(sim.solid.model, sim.solid.state)
            fluid_vtk.add(sim.fluid, sim.fstate)
        rows.append(_row(sim, probes))
        text = ",".join(columns) + "\n"
        text += "".join(",".join(f"{v:.17g}" for v in r) + "\n" for r in rows)
        write_text_atomic(series_path, text)

    summary: dict[str, Any] = {
        "case": spec.model_dump(mode="json"),
        "physics": "fsi",
        "solid_particles": sim.solid.model.n,
        "fluid_particles": sim.fluid.n_fluid,
        "fluid_dt_s": sim.dt,
        "solid_substeps": sim.substeps,
        "steps_planned": n_steps,
        "status": "running",
    }
    t0 = time.perf_counter()
    frame()
    every = out.every or n_steps
    status, error = "finished", None
    try:
        done = 0
        while done < n_steps:
            chunk = min(every - done % every, n_steps - done)
            sim.run(steps=chunk, damping=spec.simulation.damping)
            done += chunk
            if done < n_steps:
                frame()
                log.info(f"t = {sim.t:.6g} s, step {done}/{n_steps}")
    except SimulationError as exc:
        status, error = "stopped", str(exc)  # the simulation rolled back to its last good state
    except KeyboardInterrupt:
        status = "interrupted"
    frame()
    summary.update(status=status, error=error, step=int(sim.fstate.step), time_s=sim.t,
                   final=dict(zip(columns, rows[-1], strict=True)),
                   wall_time_s=time.perf_counter() - t0)  # fmt: skip
    write_text_atomic(
        os.path.join(out_dir, "summary.json"), json.dumps(summary, indent=2, default=float)
    )
    log.info(f"{status}: t = {sim.t:.6g} s, {summary['wall_time_s']:.1f} s wall")
    if error is not None:
        raise SimulationError(error)
    return summary
