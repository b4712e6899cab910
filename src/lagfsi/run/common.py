"""Running a case file: output cadence, progress, checkpoints, log file, run summary.

``run_case(case, out_dir)`` is what ``lagfsi run CASE.toml`` does. The output folder gets
``particles.pvd`` + ``particles_*.vtu`` (ParaView), ``series.csv`` (time, reactions of the
listed regions [N], probe displacements [m]), ``checkpoint.npz`` (on a cadence, on Ctrl-C and
on a blow-up: the last good state), ``run.log`` and ``summary.json``. All files are replaced
atomically.

A fluid case (``physics = "fluid"``, :mod:`lagfsi.case_fluid`) runs a
:class:`~lagfsi.fluid_sim.FluidSimulation` instead (:func:`run_fluid_case`): the same files,
checkpoints by :mod:`lagfsi.io.fluid_checkpoint` (a Ctrl-C or SIGTERM takes effect at the end of
the step in progress, so the checkpoint holds a whole step), frames by
:func:`~lagfsi.io.vtk.write_fluid_frame` and a series of the fluid's kinetic energy, mass, peak
speed, density and pressure.
"""

from __future__ import annotations

import json
import logging
import os
import signal
import threading
import time
from typing import Any

import numpy as np

from ..case.solid import Case
from ..errors import InputError, SimulationError
from ..io import checkpoint, write_text_atomic
from ..io.vtk import VtkSeries
from ..solid.results import reaction, rigid_reaction
from ..solid.simulation import Simulation

PROGRESS_SECONDS = 5.0


class Progress:
    """Progress lines: step, simulated time, dt, wall time and ETA, at most every few seconds."""

    def __init__(self, log: logging.Logger, total_steps: int, dt: float, start_step: int) -> None:
        self.log, self.total, self.dt = log, total_steps, dt
        self.start = time.perf_counter()
        self.start_step = start_step
        self.last = -1e9

    def update(self, step: int, t: float, force: bool = False) -> None:
        now = time.perf_counter()
        if not force and now - self.last < PROGRESS_SECONDS:
            return
        self.last = now
        wall = now - self.start
        done = step - self.start_step
        left = self.total - step
        eta = wall / done * left if done > 0 else float("nan")
        self.log.info(
            f"step {step}/{self.total}  t = {t:.6g} s  dt = {self.dt:.4g} s  "
            f"wall {wall:.1f} s  ETA {eta:.1f} s"
        )


def _logger(out_dir: str, quiet: bool) -> logging.Logger:
    log = logging.getLogger(f"lagfsi.run.{os.path.abspath(out_dir)}")
    log.handlers.clear()
    log.setLevel(logging.INFO)
    log.propagate = False
    fh = logging.FileHandler(os.path.join(out_dir, "run.log"))
    fh.setFormatter(logging.Formatter("%(asctime)s %(message)s"))
    log.addHandler(fh)
    if not quiet:
        sh = logging.StreamHandler()
        sh.setFormatter(logging.Formatter("%(message)s"))
        log.addHandler(sh)
    return log


class _Series:
    """Reaction and probe time series, rewritten atomically as CSV at each output."""

    def __init__(self, path: str, sim: Simulation, case: Case) -> None:
        self.path, self.sim = path, sim
        self.reactions = list(case.spec.output.reactions)
        m = sim.model
        self.probes = []
        for p in case.spec.output.probes:
            if len(p.point) != m.dim:
                raise InputError(
                    f"case.output.probes[{p.name}].point", p.point, f"{m.dim} coordinates in m"
                )
            self.probes.append(
                (p.name, int(np.argmin(np.sum((m.X - np.asarray(p.point)) ** 2, axis=1))))
            )
        axes = "xyz"[: m.dim]
        self.header = ["step", "time_s"]
        self.header += [f"reaction_{r}_{a}_N" for r in self.reactions for a in axes]
        self.header += [f"probe_{n}_u{a}_m" for n, _ in self.probes for a in axes]
        self.rigid = [rb.name for rb in m.rigid]
        self.header += [f"rigid_{r}_force_{a}_N" for r in self.rigid for a in axes]
        self.rows: list[list[float]] = []

    def record(self) -> None:
        s = self.sim.state
        row: list[float] = [s.step, s.t]
        for r in self.reactions:
            row += reaction(self.sim.model, s, r).tolist()
        for _, i in self.probes:
            row += s.u[i].tolist()
        for r in self.rigid:  # the force the particles exert on each rigid body
            row += rigid_reaction(self.sim.model, s, r).tolist()
        self.rows.append(row)

    def write(self) -> None:
        lines = [",".join(self.header)] + [",".join(f"{v:.17g}" for v in r) for r in self.rows]
        write_text_atomic(self.path, "\n".join(lines) + "\n")

    def last(self) -> dict[str, Any]:
        return dict(zip(self.header, self.rows[-1], strict=True)) if self.rows else {}


def run_case(
    case: Case, out_dir: str, restart: str | None = None, quiet: bool = False
) -> dict[str, Any]:
    """Run ``case``, writing its outputs to ``out_dir``; returns the run summary."""
    try:
        os.makedirs(out_dir, exist_ok=True)
        probe = os.path.join(out_dir, ".write-test")
        with open(probe, "w"):
            pass
        os.unlink(probe)
    except OSError as exc:
        raise InputError(
            "output folder", out_dir, f"a folder that can be written ({exc.strerror})"
        ) from None
    if case.physics == "fluid":
        return run_fluid_case(case, out_dir, quiet, restart=restart)
    if case.physics == "fsi":
        from ..case.fsi import check_no_restart
        from .fsi import run_fsi_case

        check_no_restart(restart)
        return run_fsi_case(case, out_dir, quiet)
    log = _logger(out_dir, quiet)
    spec = case.spec
    model = case.build()
    sim = Simulation(model, dt=spec.simulation.dt, safety=spec.simulation.safety, log=log.info)
    series = _Series(os.path.join(out_dir, "series.csv"), sim, case)
    vtk = VtkSeries(out_dir) if spec.output.vtk else None
    ckpt = os.path.join(out_dir, "checkpoint.npz")
    t0 = time.perf_counter()
    summary: dict[str, Any] = {
        "case": case.spec.model_dump(mode="json"),
        "particles": model.n,
        "bonds": int(model.bond_offsets[-1]),
        "dt_s": sim.dt,
        "status": "running",
    }
    if restart:
        checkpoint.restore(sim, checkpoint.load(restart))
        _resume_outputs(series, vtk, sim.state.step, sim.state.t)
        log.info(f"restarted from {restart} at step {sim.state.step}, t = {sim.state.t:.6g} s")
    try:
        if spec.simulation.mode == "static":
            info = sim.solve_static(tol=spec.simulation.tol, max_iter=spec.simulation.max_iter)
            summary.update(
                iterations=info.iterations, residual=info.residual, converged=info.converged
            )
            summary["status"] = "converged" if info.converged else "not converged"
            _output(sim, series, vtk)
        else:
            _run_dynamic(case, sim, series, vtk, ckpt, log, summary)
    except KeyboardInterrupt:
        checkpoint.save(ckpt, sim, case.text)
        log.info(f"interrupted at step {sim.state.step}: checkpoint written to {ckpt}")
        summary["status"] = "interrupted"
        _finish(out_dir, summary, sim, series, t0)
        raise
    except SimulationError as exc:
        # the simulation rolled back to its last good state: keep it
        checkpoint.save(ckpt, sim, case.text)
        _output(sim, series, vtk)
        summary.update(status="failed", error=str(exc))
        log.info(f"run stopped: {exc}; last good state written to {ckpt} and the output series")
        _finish(out_dir, summary, sim, series, t0)
        raise
    _finish(out_dir, summary, sim, series, t0)
    log.info(f"done: {summary['status']}, {summary['wall_time_s']:.2f} s; output in {out_dir}")
    return summary


def _run_dynamic(case, sim, series, vtk, ckpt, log, summary) -> None:
    s = case.spec.simulation
    if s.steps is not None:
        total = s.steps
    elif s.end_time is not None:
        total = int(np.ceil(s.end_time / sim.dt - 1e-9))
    else:
        raise InputError(
            "case.simulation", "no end_time or steps", "end_time [s] or steps for a dynamic run"
        )
    out = case.spec.output
    progress = Progress(log, total, sim.dt, sim.state.step)
    if sim.state.step == 0:
        _output(sim, series, vtk)
    # chunk at every output / checkpoint boundary; chunking does not change the dynamics
    marks = [k for k in (out.every, out.checkpoint_every) if k > 0]
    # Ctrl-C / SIGTERM stop the run between two steps, so the checkpoint holds a whole step
    with _Interrupts() as interrupts:
        while sim.state.step < total:
            step = sim.state.step
            nxt = min([total] + [(step // k + 1) * k for k in marks])
            sim.run(steps=min(nxt - step, 1000), callback=lambda _s: interrupts.check())
            progress.update(sim.state.step, sim.state.t)
            if out.every and sim.state.step % out.every == 0:
                _output(sim, series, vtk)
            if out.checkpoint_every and sim.state.step % out.checkpoint_every == 0:
                checkpoint.save(ckpt, sim, case.text)
    progress.update(sim.state.step, sim.state.t, force=True)
    if not (out.every and sim.state.step % out.every == 0):
        _output(sim, series, vtk)
    summary.update(status="finished", steps=sim.state.step, time_s=sim.state.t)


def _output(sim: Simulation, series: _Series, vtk: VtkSeries | None) -> None:
    series.record()
    series.write()
    if vtk is not None:
        vtk.add(sim.model, sim.state)


def _finish(out_dir: str, summary: dict, sim: Simulation, series: _Series, t0: float) -> None:
    summary["wall_time_s"] = time.perf_counter() - t0
    summary["final"] = series.last()
    summary["step"] = sim.state.step
    summary["time_s"] = sim.state.t
    write_text_atomic(
        os.path.join(out_dir, "summary.json"), json.dumps(summary, indent=2, default=float)
    )


# -- fluid cases ------------------------------------------------------------------------------
class _FluidSeries:
    """The fluid's global quantities at each frame, rewritten atomically as CSV: kinetic
    energy [J] and mass [kg] (per metre of depth in 2-D), peak speed [m/s], density range
    [kg/m^3], pressure range [Pa], the last step size [s]."""

    header = [
        "step", "time_s", "dt_s", "kinetic_energy_J", "fluid_mass_kg", "max_speed_m_s",
        "min_density_kg_m3", "max_density_kg_m3", "min_pressure_Pa", "max_pressure_Pa",
    ]  # fmt: skip

    def __init__(self, path: str, sim) -> None:
        self.path, self.sim = path, sim
        self.rows: list[list[float]] = []

    def record(self) -> None:
        sim, st = self.sim, self.sim.state
        nf = sim.model.n_fluid
        v, rho, p = st.v[:nf], st.rho[:nf], st.p[:nf]
        speed = float(np.sqrt(np.max(np.einsum("ij,ij->i", v, v), initial=0.0)))
        self.rows.append(
            [st.step, st.t, st.dt, sim.kinetic_energy(), sim.fluid_mass(), speed,
             float(rho.min()), float(rho.max()), float(p.min()), float(p.max())]
        )  # fmt: skip

    write = _Series.write
    last = _Series.last


class _Interrupts:
    """Ctrl-C (SIGINT) and SIGTERM while a case runs: the first one is noted and
    :meth:`check` (called after every step) raises KeyboardInterrupt, so the run stops between
    two steps with a whole state to checkpoint; a second one raises at once (mid-step: no
    checkpoint is written then, the last one is kept). Handlers are restored on exit."""

    SIGNALS = (signal.SIGINT, signal.SIGTERM)

    def __init__(self) -> None:
        self.pending = False
        self.clean = False  # True when the interrupt was raised between steps

    def __enter__(self) -> _Interrupts:
        self.previous = []
        if threading.current_thread() is not threading.main_thread():
            return self  # e.g. a Dask worker thread: signals belong to the main thread
        self.previous = [(sig, signal.getsignal(sig)) for sig in self.SIGNALS]
        for sig in self.SIGNALS:
            signal.signal(sig, self._note)
        return self

    def __exit__(self, *exc) -> None:
        for sig, handler in self.previous:
            if handler is not None:
                signal.signal(sig, handler)

    def _note(self, signum, frame) -> None:
        if self.pending:
            raise KeyboardInterrupt
        self.pending = True

    def check(self) -> None:
        if self.pending:
            self.clean = True
            raise KeyboardInterrupt


def run_fluid_case(
    case, out_dir: str, quiet: bool = False, restart: str | None = None
) -> dict[str, Any]:
    """Run a fluid case (:class:`~lagfsi.case_fluid.FluidCase`) into ``out_dir`` (writable):
    VTK frames on the ``[output]`` cadence (and the first and last state), series.csv,
    run.log, summary.json, checkpoint.npz (every ``checkpoint_every`` steps, on Ctrl-C /
    SIGTERM at the end of the step in progress, and the last good state on a blow-up). A drag
    ``damping`` [1/s] acts until ``damping_time`` [s] first. ``restart``: a checkpoint of
    this case to continue from; the continuation is bit-identical to an uninterrupted run."""
    from functools import partial

    from ..fluid.simulation import FluidSimulation
    from ..fluid.step import time_step_limits
    from ..io import fluid_checkpoint
    from ..io.vtk import write_fluid_frame

    log = _logger(out_dir, quiet)
    spec = case.spec
    s, out = spec.simulation, spec.output
    model = case.build()
    sim = FluidSimulation(model, dt=s.dt, log=log.info)
    series = _FluidSeries(os.path.join(out_dir, "series.csv"), sim)
    writer = partial(write_fluid_frame, walls=out.walls)
    vtk = VtkSeries(out_dir, writer=writer) if out.vtk else None
    ckpt = os.path.join(out_dir, "checkpoint.npz")
    t0 = time.perf_counter()
    summary: dict[str, Any] = {
        "case": spec.model_dump(mode="json"),
        "physics": "fluid",
        "fluid_particles": model.n_fluid,
        "wall_particles": model.n_wall,
        "dt_limits_s": time_step_limits(model, sim.state),
        "dt_s": sim.dt0,
        "status": "running",
    }
    # run-loop values a restart needs besides the simulation's own: the settling-drag phase
    # and the next every_time frame mark [s]
    loop: dict[str, Any] = {"phase": "drag" if s.damping > 0 else "free"}
    loop["next_time"] = out.every_time
    if restart:
        loop.update(fluid_checkpoint.restore(sim, fluid_checkpoint.load(restart), restart))
        _resume_outputs(series, vtk, sim.state.step, sim.state.t)
        summary["restarted_from"] = {"file": restart, "step": sim.state.step, "t_s": sim.state.t}
        log.info(f"restarted from {restart} at step {sim.state.step}, t = {sim.state.t:.6g} s")
    last_out = [-1]
    last_log = [-1e9]
    stop = _Interrupts()

    def save() -> None:
        fluid_checkpoint.save(ckpt, sim, case.text, loop)

    def output() -> None:
        if last_out[0] == sim.state.step:
            return
        last_out[0] = sim.state.step
        series.record()
        series.write()
        if vtk is not None:
            vtk.add(model, sim.state)

    def progress(force: bool = False) -> None:
        now = time.perf_counter()
        if not force and now - last_log[0] < PROGRESS_SECONDS:
            return
        last_log[0] = now
        st, wall = sim.state, now - t0
        if s.steps is not None:
            goal, frac = f"{s.steps} steps", st.step / s.steps
        else:
            goal, frac = f"t = {s.end_time:.6g} s", st.t / s.end_time
        eta = wall * (1 - frac) / frac if frac > 0 else float("nan")
        log.info(
            f"step {st.step}  t = {st.t:.6g} s (to {goal})  dt = {st.dt:.4g} s  "
            f"wall {wall:.1f} s  ETA {eta:.1f} s"
        )

    def on_step(_sim) -> None:
        st = sim.state
        if out.every and st.step % out.every == 0:
            output()
        elif out.every_time and st.t >= loop["next_time"] * (1 - 1e-12):
            output()
            loop["next_time"] = (np.floor(st.t / out.every_time + 1e-9) + 1) * out.every_time
        if out.checkpoint_every and st.step % out.checkpoint_every == 0:
            save()
        progress()
        stop.check()  # a Ctrl-C / SIGTERM during this step stops here, between steps

    if sim.state.step == 0:
        output()
    try:
        with stop:
            if loop["phase"] == "drag" and s.damping > 0:
                sim.run(t_end=s.damping_time, damping=s.damping, callback=on_step)
                loop["phase"] = "free"
                log.info(f"drag of {s.damping:g} 1/s released at t = {sim.state.t:.6g} s")
            if s.steps is not None:
                sim.run(steps=max(s.steps - sim.state.step, 0), callback=on_step)
            else:
                sim.run(t_end=s.end_time, callback=on_step)
    except KeyboardInterrupt:
        summary["status"] = "interrupted"
        if stop.clean:
            save()
            log.info(f"interrupted at step {sim.state.step}: checkpoint written to {ckpt}")
        else:
            log.info(
                f"interrupted inside step {sim.state.step} (a second signal): no checkpoint "
                f"written; the last one in {ckpt}, if any, is kept"
            )
        _finish(out_dir, summary, sim, series, t0)
        raise
    except SimulationError as exc:
        save()  # the simulation rolled back to its last good state: keep it
        output()
        summary.update(status="failed", error=str(exc))
        log.info(f"run stopped: {exc}; last good state written to {ckpt} and the output series")
        _finish(out_dir, summary, sim, series, t0)
        raise
    output()
    progress(force=True)
    summary.update(status="finished", steps=sim.state.step, neighbour_rebuilds=sim.nlist.rebuilds)
    _finish(out_dir, summary, sim, series, t0)
    log.info(f"done: {summary['status']}, {summary['wall_time_s']:.2f} s; output in {out_dir}")
    return summary


def _resume_outputs(series, vtk, step: int, t: float) -> None:
    """A restart into the folder of the run it continues keeps that run's series rows up to
    the checkpoint's step and its frames up to its time: nothing written before is lost."""
    import csv
    import xml.etree.ElementTree as ET

    if os.path.exists(series.path):
        with open(series.path, newline="") as fh:
            rows = list(csv.reader(fh))
        if rows and rows[0] == series.header:
            series.rows = [[float(v) for v in r] for r in rows[1:] if r and float(r[0]) <= step]
    if vtk is not None:
        index = os.path.join(vtk.folder, f"{vtk.name}.pvd")
        if os.path.exists(index):
            try:
                sets = ET.parse(index).getroot().iter("DataSet")
                vtk.entries = [
                    (float(e.get("timestep")), e.get("file"))
                    for e in sets
                    if float(e.get("timestep")) <= t
                    and os.path.exists(os.path.join(vtk.folder, e.get("file")))
                ]
            except ET.ParseError:
                vtk.entries = []
