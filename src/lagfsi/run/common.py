"""The one driver of a run into an output folder, for solid, fluid and coupled cases alike.

``run_case(case, out_dir)`` is what ``lagfsi run CASE`` does. The physics gives a
:class:`PhysicsRun` (``lagfsi.run.solid``, ``.fluid``, ``.fsi``: the simulation, its series
columns and its frames); everything else is here, once:

- the output folder (checked writable), ``run.log`` and the progress lines with an ETA;
- the frame cadence (``[output] every`` steps or ``every_time`` seconds, and the first and
  last state), ``series.csv`` rewritten atomically after every frame;
- checkpoints (``checkpoint_every``, and on Ctrl-C / SIGTERM / a blow-up: the last good
  state) and restarts that continue bit for bit, keeping the earlier run's rows and frames;
- Ctrl-C and SIGTERM: the first one stops the run at the end of the step in progress, with a
  checkpoint, a frame and a series row of that whole step; a second one stops at once,
  without a checkpoint;
- ``summary.json`` with one status vocabulary: ``running``, ``finished``, ``converged``,
  ``not converged`` (a static solve), ``interrupted``, ``failed``.

All files are replaced atomically (:mod:`lagfsi.io`).
"""

from __future__ import annotations

import csv
import glob
import json
import logging
import math
import os
import signal
import sys
import threading
import time
from collections.abc import Callable
from typing import Any, ClassVar

import numpy as np

from ..case import Case
from ..errors import InputError, SimulationError
from ..io import checkpoint, write_text_atomic
from .estimate import check_fits
from .live import LiveView, ViewRequest

#: Seconds between progress lines.
PROGRESS_SECONDS = 5.0
#: What a restart may change in the case: the run's length and the output's cadence. Any other
#: change (a material, the geometry, the method, dt, the series' columns) is refused, naming it.
SAFE_CHANGES = ("simulation.steps", "simulation.end_time", "output.every", "output.every_time",
                "output.vtk", "output.checkpoint_every", "output.walls")  # fmt: skip
#: The status words of summary.json.
STATUSES = ("running", "finished", "converged", "not converged", "interrupted", "failed")


class Series:
    """Rows of numbers under a header, rewritten atomically as CSV (``path``) on each write."""

    def __init__(self, path: str, header: list[str]) -> None:
        self.path, self.header = path, header
        self.rows: list[list[float]] = []

    def add(self, row: list[float]) -> None:
        self.rows.append(row)
        lines = [",".join(self.header)] + [",".join(f"{v:.17g}" for v in r) for r in self.rows]
        write_text_atomic(self.path, "\n".join(lines) + "\n")

    def last(self) -> dict[str, float]:
        return dict(zip(self.header, self.rows[-1], strict=True)) if self.rows else {}

    def keep_until(self, step: int) -> None:
        """Keep the rows an earlier run wrote here up to ``step`` (a restart continuing it)."""
        if not os.path.exists(self.path):
            return
        with open(self.path, newline="") as fh:
            rows = list(csv.reader(fh))
        if rows and rows[0] == self.header:
            k = self.header.index("step")
            self.rows = [[float(v) for v in r] for r in rows[1:] if r and float(r[k]) <= step]


class PhysicsRun:
    """What one physics gives the driver (subclasses in lagfsi.run.solid, .fluid, .fsi).

    ``sim`` the simulation (a :class:`~lagfsi.core.stepping.Stepper` with ``checkpoint`` and
    ``restore``); ``columns`` the series header (starting with ``step``, ``time_s``);
    ``initial_frame``: write a frame of the state at t = 0.
    """

    physics: ClassVar[str] = ""
    KINDS: ClassVar[dict[str, type[PhysicsRun]]] = {}
    initial_frame = True
    columns: list[str]

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        PhysicsRun.KINDS[cls.physics] = cls

    def __init__(self, case: Case, out_dir: str, log: logging.Logger) -> None:
        self.case, self.out_dir, self.log = case, out_dir, log
        self.sim: Any = None

    def goal(self) -> tuple[int | None, float | None]:
        """(total steps, or None; end time [s], or None) of the run, for the progress line."""
        raise NotImplementedError

    def run(self, on_step: Callable[[Any], None], on_check: Callable[[Any], None]) -> str:
        """Run to the end, calling ``on_step(sim)`` after every step (``on_check(sim)``
        instead in a static solve); returns the final status word."""
        raise NotImplementedError

    def row(self) -> list[float]:
        """The series row of the current state (``columns``)."""
        raise NotImplementedError

    def frames(self) -> None:
        """Write the current state's frames."""

    def keep_frames_until(self, t: float) -> None:
        """Keep an earlier run's frames up to time ``t`` [s] (a restart continuing it)."""

    def describe(self) -> dict[str, Any]:
        """The summary's entries of this physics (counts, steps)."""
        return {}

    def view_fields(self) -> dict[str, tuple[str, ...]]:
        """The point sets a live view shows and the fields (lagfsi.run.live.FIELDS) of each."""
        return {}

    def default_view_field(self) -> str:
        """The field a live view colours by unless told."""
        raise NotImplementedError

    def view(self, field: str) -> list[tuple[str, Any, Any]]:
        """The point sets of the current state: (name, positions (n, dim) [m], the values
        (n,) of ``field`` in SI units, or None where the set does not have it)."""
        raise NotImplementedError

    def extra(self) -> dict[str, float | str]:
        """Run-loop values a checkpoint keeps (e.g. the settling phase)."""
        return {}

    def restore_extra(self, extra: dict[str, float | str]) -> None:
        """Take back :meth:`extra`'s values from a checkpoint."""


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


class Progress:
    """One progress line format for every run: step, simulated time, step size, wall time and
    the ETA, at most every PROGRESS_SECONDS. The ETA is measured from the first step on, which
    it leaves out: that one compiles the step's kernels on a first run."""

    def __init__(self, log: logging.Logger, goal: tuple[int | None, float | None], sim) -> None:
        self.log, (self.steps, self.end_time) = log, goal
        self.start = time.perf_counter()
        self.step0, self.t0 = sim.step, sim.t
        self.last = -math.inf
        self.warm = False  # the reference is taken after the first step

    def fraction(self, sim) -> float:
        if self.steps is not None and self.steps > self.step0:
            return (sim.step - self.step0) / (self.steps - self.step0)
        if self.end_time is not None and self.end_time > self.t0:
            return (sim.t - self.t0) / (self.end_time - self.t0)
        return math.nan

    def update(self, sim, force: bool = False) -> None:
        now = time.perf_counter()
        first = not self.warm
        if first:  # the first step (compiled on a first run) is not the pace of the rest
            self.log.info(f"first step done in {now - self.start:.2f} s")
            self.warm, self.start, self.step0, self.t0 = True, now, sim.step, sim.t
        if not force and now - self.last < PROGRESS_SECONDS:
            return
        self.last = now
        wall, frac = now - self.start, self.fraction(sim)
        eta = wall * (1 - frac) / frac if frac > 0 else math.nan
        goal = (
            f"{self.steps} steps" if self.steps is not None
            else f"t = {self.end_time:.6g} s" if self.end_time is not None else "equilibrium"
        )  # fmt: skip
        self.log.info(
            f"step {sim.step}  t = {sim.t:.6g} s (to {goal})  dt = {sim.dt:.4g} s  "
            f"wall {wall:.1f} s  ETA {eta:.1f} s"
        )


class Interrupts:
    """Ctrl-C (SIGINT) and SIGTERM while a case runs. Once the run steps (``deferred``) the
    first one is noted and :meth:`check` (called after every step) raises KeyboardInterrupt,
    so the run stops between two steps with a whole state to checkpoint; a second one raises
    at once (mid-step: no checkpoint is written then, the last one is kept). While the run is
    set up (building, compiling) a signal raises at once. A raise can land inside a callback
    from compiled code (LLVM calls back into Python while numba compiles), which swallows it
    and reports it to ``sys.unraisablehook``: then it is raised again :attr:`RETRY_S` seconds
    later (SIGALRM), until :meth:`settle` says it was caught. Handlers are restored on exit;
    they are installed only in the main thread (a Dask worker's runs take no signals)."""

    SIGNALS = (signal.SIGINT, signal.SIGTERM)
    #: Seconds from a swallowed interrupt to its next raise.
    RETRY_S = 0.05

    def __init__(self) -> None:
        self.pending = False
        self.clean = False  # True when the interrupt was raised between steps
        #: False while a run is set up (a signal raises at once), True once it steps
        self.deferred = False
        self.settled = False  # True once the setup's interrupt was caught: no more raises
        self.previous: list = []

    def __enter__(self) -> Interrupts:
        if threading.current_thread() is not threading.main_thread():
            return self  # e.g. a Dask worker thread: signals belong to the main thread
        self.previous = [(sig, signal.getsignal(sig)) for sig in (*self.SIGNALS, signal.SIGALRM)]
        for sig in self.SIGNALS:
            signal.signal(sig, self._note)
        signal.signal(signal.SIGALRM, self._retry)
        self.unraisablehook = sys.unraisablehook
        sys.unraisablehook = self._unraisable
        return self

    def __exit__(self, *exc) -> None:
        if not self.previous:
            return
        self.settle()
        for sig, handler in self.previous:
            if handler is not None:
                signal.signal(sig, handler)
        sys.unraisablehook = self.unraisablehook

    def _note(self, signum, frame) -> None:
        first = not self.pending
        self.pending = True
        if not (self.deferred and first):
            raise KeyboardInterrupt

    def _unraisable(self, info) -> None:
        """A swallowed interrupt is raised again shortly; neither it nor what it broke in the
        callback is printed."""
        if not self.pending:
            self.unraisablehook(info)
        elif issubclass(info.exc_type, KeyboardInterrupt) and not self.settled:
            signal.setitimer(signal.ITIMER_REAL, self.RETRY_S)

    def _retry(self, signum, frame) -> None:
        if self.pending and not self.settled:
            raise KeyboardInterrupt

    def settle(self) -> None:
        """The interrupt was caught: raise it no more."""
        self.settled = True
        if self.previous:
            signal.setitimer(signal.ITIMER_REAL, 0.0)

    def check(self) -> None:
        if self.pending:
            self.clean = True
            raise KeyboardInterrupt


def _json(value: Any) -> Any:
    """``value`` with non-finite floats as None (strict JSON has no Infinity or NaN)."""
    if isinstance(value, dict):
        return {k: _json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json(v) for v in value]
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    return value


def flatten(data: Any, prefix: str = "") -> dict[str, Any]:
    """A case dict as {dotted key: value} (list items by index: ``bodies.0.shape.radius``)."""
    if isinstance(data, dict):
        items = data.items()
    elif isinstance(data, list):
        items = ((str(k), v) for k, v in enumerate(data))
    else:
        return {prefix: data}
    out: dict[str, Any] = {}
    for k, v in items:
        out.update(flatten(v, f"{prefix}.{k}" if prefix else str(k)))
    return out


def case_changes(old: dict, new: dict) -> list[str]:
    """The dotted keys whose values differ between two case dicts (or that only one has)."""
    a, b = flatten(old), flatten(new)
    return sorted(k for k in a.keys() | b.keys() if a.get(k, None) != b.get(k, None))


def _check_restart(case: Case, written: dict, path: str, log: logging.Logger) -> None:
    """Refuse a checkpoint written by a case that differs from ``case`` in more than
    :data:`SAFE_CHANGES`, naming the keys; log the safe changes."""
    changes = case_changes(written, case.data)
    unsafe = [k for k in changes if k not in SAFE_CHANGES]
    if unsafe:
        raise InputError(
            "restart",
            path,
            f"a checkpoint of this case (it was written with a different {', '.join(unsafe)}; "
            f"a restart may change only {', '.join(SAFE_CHANGES)})",
        )
    flat_old, flat_new = flatten(written), flatten(case.data)
    for k in changes:
        log.info(f"restart: {k} = {flat_old.get(k)} -> {flat_new.get(k)}")


#: The files a run writes into its folder (and the temporary ones of an interrupted write).
RUN_FILES = ("*.vtu", "*.pvd", "series.csv", "summary.json", "run.log", "checkpoint.npz",
             ".tmp-*")  # fmt: skip


def _prepare_folder(out_dir: str, restart: str | None, overwrite: bool) -> None:
    """A fresh run refuses a folder that holds another run's files unless ``overwrite`` (then
    removes them); a restart removes the temporary files a killed write left. Frames past the
    checkpoint go when the restart rewrites the index (:meth:`PhysicsRun.keep_frames_until`)."""
    found = sorted({p for pattern in RUN_FILES for p in glob.glob(os.path.join(out_dir, pattern))})
    if restart:
        for p in glob.glob(os.path.join(out_dir, ".tmp-*")):
            os.unlink(p)
        return
    if found and not overwrite:
        raise InputError(
            "output folder",
            out_dir,
            f"a folder without another run's files (it holds {len(found)}, e.g. "
            f"{os.path.basename(found[0])}): --overwrite replaces them, --restart continues that run",
        )
    for p in found:
        os.unlink(p)


def _check_folder(out_dir: str) -> None:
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


def _interrupted_by_a_signal(exc: BaseException) -> bool:
    """True for a KeyboardInterrupt, or a SystemError that one caused (a signal handler that
    raised while compiled code was returning)."""
    while exc is not None:
        if isinstance(exc, KeyboardInterrupt):
            return True
        exc = exc.__cause__ or exc.__context__
    return False


def run_case(
    case: Case,
    out_dir: str,
    restart: str | None = None,
    quiet: bool = False,
    overwrite: bool = False,
    view: ViewRequest | None = None,
) -> dict[str, Any]:
    """Run ``case`` into ``out_dir`` (module docstring); returns the run summary. A run that
    fails raises SimulationError, an interrupted one KeyboardInterrupt, after writing the
    checkpoint, the last frame and the summary. A folder that holds another run's files is
    refused unless ``overwrite`` (which removes them) or ``restart`` (which continues it).
    ``view``: a live window, movie or screenshot of the run (:mod:`lagfsi.run.live`)."""
    if view is not None:
        view.check()
    _check_folder(out_dir)
    _prepare_folder(out_dir, restart, overwrite)
    log = _logger(out_dir, quiet)
    summary: dict[str, Any] = {"case": case.data, "physics": case.physics, "status": "running"}
    t_setup = time.perf_counter()

    def write_summary() -> None:
        text = json.dumps(_json(summary), indent=2, allow_nan=False)
        write_text_atomic(os.path.join(out_dir, "summary.json"), text)

    # Ctrl-C / SIGTERM are ours for the whole run: while it is set up (building, compiling) a
    # signal stops it at once; once it steps, the first one stops it at the end of the step
    with Interrupts() as stop:
        try:
            log.info(
                f"setting up {case.name} ({case.physics}); the kernels compile on the first "
                "run and load from a cache after that"
            )
            size = check_fits(case)  # before anything is built
            log.info(f"{size.particles:,} particles, about {size.bytes / 2**30:.2g} GiB estimated")
            job = PhysicsRun.KINDS[case.physics](case, out_dir, log)
            if stop.pending:  # every raise of it was swallowed (see Interrupts)
                raise KeyboardInterrupt
        except BaseException as exc:
            stop.settle()
            # an interrupt raised inside the compiler can surface as another error there
            if not (stop.pending or _interrupted_by_a_signal(exc)):
                raise
            log.info("interrupted while setting up: nothing run, no checkpoint written")
            summary.update(status="interrupted", step=0, time_s=0.0,
                           setup_s=time.perf_counter() - t_setup)  # fmt: skip
            write_summary()
            raise KeyboardInterrupt from None
        setup_s = time.perf_counter() - t_setup
        log.info(f"set up in {setup_s:.1f} s (compile included)")
        stop.deferred = True
        return _run(case, job, out_dir, restart, log, stop, summary, setup_s, write_summary, view)


def _run(case, job, out_dir, restart, log, stop, summary, setup_s, write_summary, view):
    """The run of a set-up ``job`` (:func:`run_case`'s second half)."""
    sim, out = job.sim, case.spec.output
    series = Series(os.path.join(out_dir, "series.csv"), job.columns)
    ckpt = os.path.join(out_dir, "checkpoint.npz")
    t0 = time.perf_counter()
    summary.update(job.describe())
    summary["setup_s"] = setup_s
    loop: dict[str, Any] = {"next_time": out.every_time}
    if restart:
        data, extra, _ = checkpoint.load(restart, case.physics)
        if "case_data" in extra:
            _check_restart(case, json.loads(str(extra["case_data"])), restart, log)
        sim.restore(data, restart)
        job.restore_extra(extra)
        loop["next_time"] = float(extra.get("next_time", loop["next_time"]))
        series.keep_until(sim.step)
        job.keep_frames_until(sim.t)
        summary["restarted_from"] = {"file": restart, "step": sim.step, "t_s": sim.t}
        log.info(f"restarted from {restart} at step {sim.step}, t = {sim.t:.6g} s")
    progress = Progress(log, job.goal(), sim)
    written = [-1]
    live = None
    if view is not None and view.wanted:
        live = LiveView(job, view, f"lagfsi: {case.name}", log.info)

    def output() -> None:
        if written[0] == sim.step:
            return
        written[0] = sim.step
        series.add(job.row())
        job.frames()
        if live is not None:
            live.frame()

    def save() -> None:
        extra = {**loop, **job.extra(), "case_data": json.dumps(case.data)}
        checkpoint.save(ckpt, case.physics, sim.checkpoint(), case.text, extra)

    def on_check(_sim) -> None:
        progress.update(sim)
        stop.check()  # a Ctrl-C / SIGTERM during this step stops here, between steps

    def on_step(_sim) -> None:
        if out.every and sim.step % out.every == 0:
            output()
        elif out.every_time and sim.t >= loop["next_time"] * (1 - 1e-12):
            output()
            loop["next_time"] = (math.floor(sim.t / out.every_time + 1e-9) + 1) * out.every_time
        if out.checkpoint_every and sim.step % out.checkpoint_every == 0:
            save()
        if live is not None:
            live.tick()
        on_check(sim)

    def finish(status: str) -> None:
        summary.update(status=status, step=sim.step, time_s=sim.t, final=series.last(),
                       wall_time_s=time.perf_counter() - t0, **job.describe())  # fmt: skip
        if live is not None:
            summary["view"] = live.stats()
        write_summary()

    try:
        if sim.step == 0 and job.initial_frame:
            output()
        try:
            stop.check()  # a signal that came while the run was set up
            status = job.run(on_step, on_check)
        except BaseException as exc:
            if isinstance(exc, SimulationError):
                save()  # the simulation rolled back to its last good state: keep it
                output()
                summary["error"] = str(exc)
                log.info(
                    f"run stopped: {exc}; last good state written to {ckpt} and the output series"
                )
                finish("failed")
                raise
            if not _interrupted_by_a_signal(exc):
                raise
            if stop.clean:  # a whole step: keep it (checkpoint) and show it (frame, series row)
                save()
                output()
                log.info(f"interrupted at step {sim.step}: checkpoint written to {ckpt}")
            else:
                log.info(
                    f"interrupted inside step {sim.step} (a second signal): no checkpoint written; "
                    f"the last one in {ckpt}, if any, is kept"
                )
            finish("interrupted")
            raise KeyboardInterrupt from None
        output()
        progress.update(sim, force=True)
        finish(status)
        log.info(
            f"done: {status} in {setup_s + summary['wall_time_s']:.2f} s (set-up and compile "
            f"{setup_s:.2f} s, the run {summary['wall_time_s']:.2f} s); output in {out_dir}"
        )
        return summary
    finally:
        if live is not None:  # the movie and screenshot so far are kept, whatever happened
            live.close()
