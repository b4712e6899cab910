"""Running an SPH fluid: :class:`FluidSimulation`, the run loop with the time-step control and
the blow-up and leak checks, rolling back to the last good state on failure. One step is
:func:`lagfsi.fluid.step.fluid_step`. SI units.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from ..core import Stepper
from ..errors import InputError, SimulationError
from .model import FluidModel, FluidState
from .open_boundary import hold, impose, kernel_fit
from .step import (
    VerletList,
    _extremes,
    check_leaks,
    fluid_rates,
    fluid_state_problem,
    fluid_step,
    time_step_limits,
)
from .walls import wall_forces

Array = np.ndarray


class FluidSimulation(Stepper):
    """A fluid model and its evolving state; the run loop is
    :class:`~lagfsi.core.stepping.Stepper` (``run(steps=... | t_end=..., damping=...)``).

    ``dt`` [s]: a fixed step (refused above the limits at the start); default adaptive, the
    minimum of the acoustic, viscous and force limits, re-evaluated every step.
    ``log``: where progress lines go (print; None for silence). Every ``check_every`` steps
    the state is checked (finite values, positive density, Mach number below 1) and kept as
    the last good state; a failed check or a leak raises SimulationError and rolls back.
    """

    #: Mach number at which the weakly-compressible model is taken to have broken down.
    MAX_MACH = 1.0
    #: An adaptive step this much below the first one means the run is collapsing.
    MIN_DT_RATIO = 1e-4

    def __init__(
        self,
        model: FluidModel,
        dt: float | None = None,
        log: Callable[[str], None] | None = print,
        check_every: int = 20,
    ) -> None:
        self.model = model
        self.log = log or (lambda _msg: None)
        self.check_every = int(check_every)
        self.state = FluidState.initial(model)
        self.nlist = VerletList(model)
        try:
            self.nlist.update(self.state, force=True)
        except SimulationError as exc:
            raise InputError("fluid", "initial state", f"no fluid inside walls ({exc})") from exc
        if model.open_boundaries:
            impose(model, self.state)
        fluid_rates(model, self.state, self.nlist)
        if model.open_boundaries:
            hold(self.state)
        lim = time_step_limits(model, self.state)
        self.dt0 = lim["dt"]
        if dt is not None:
            if not (isinstance(dt, (int, float)) and np.isfinite(dt) and dt > 0):
                raise InputError("dt", dt, "a time step > 0 s")
            if dt > lim["dt"]:
                raise InputError("dt", dt, f"a time step <= the stable step {lim['dt']:.4g} s")
            self.dt0 = float(dt)
        self.fixed_dt = dt
        self.log(model.describe())
        self.log(
            "time step: acoustic {acoustic:.4g} s, viscous {viscous:.4g} s, force {force:.4g} s"
            " -> dt = {dt:.4g} s".format(**lim)
            + (" (adaptive)" if dt is None else f"; fixed dt = {self.dt0:.4g} s")
        )
        self._good = self.state.snapshot()

    # -- the run loop's hooks (lagfsi.core.stepping) ------------------------------------------
    FIXED_STEP = False  # the adaptive step lands the last one on t_end

    @property
    def t(self) -> float:
        return self.state.t

    @property
    def step(self) -> int:
        return self.state.step

    @property
    def dt(self) -> float:
        """The last step's size [s] (before the first: the first one's)."""
        return self.state.dt or self.dt0

    def step_size(self) -> float:
        """The next step [s]: the fixed one, or the current minimum of the limits."""
        if self.fixed_dt is not None:
            return self.dt0
        dt = time_step_limits(self.model, self.state)["dt"]
        if dt < self.MIN_DT_RATIO * self.dt0:
            _, a2, ia, _ = _extremes(self.state.v, self.state.a, self.state.rho, self.state.n_fluid)
            self.fail(
                f"the time step collapsed to {dt:.3g} s (from {self.dt0:.3g} s) at t = "
                f"{self.state.t:.6g} s: particle {int(self.state.ids[ia])} at "
                f"{self.state.x[ia].tolist()} has |a| = {math.sqrt(a2):.3g} m/s^2; the run has "
                "most likely gone unstable"
            )
        return dt

    def check_options(self, options: dict) -> None:
        unknown = sorted(set(options) - {"damping"})
        if unknown:
            raise InputError("run", unknown, "only damping (a drag rate in 1/s)")
        damping = options.get("damping", 0.0)
        if not (isinstance(damping, (int, float)) and np.isfinite(damping) and damping >= 0):
            raise InputError("damping", damping, "a drag rate >= 0 (1/s)")

    def advance(self, dt: float, damping: float = 0.0) -> None:
        """One step (:func:`~lagfsi.fluid.step.fluid_step`); ``damping`` [1/s] an artificial
        drag for settling runs."""
        fluid_step(self.model, self.state, self.nlist, dt, float(damping))

    def problem(self) -> str | None:
        return fluid_state_problem(self.model, self.state, self.MAX_MACH)

    def final_problem(self) -> str | None:
        try:
            check_leaks(self.model, self.state)
        except SimulationError as exc:
            return str(exc)
        return self.problem()

    def keep_good(self) -> None:
        self._good = self.state.snapshot(into=self._good)

    def restore_good(self) -> None:
        self.state = self._good.restored()
        try:
            self.nlist.update(self.state, force=True)
        except SimulationError:
            pass  # the good state is kept as it is; the failure's message says what went wrong

    # -- checkpoints --------------------------------------------------------------------------
    def checkpoint(self) -> dict[str, Array]:
        """Everything a restart needs to continue bit for bit: the state's arrays (the fluid
        rows in their current order) and t, step, dt; the Verlet list as it stands (its rows,
        the positions it was built at, its rebuild count: a restart neither re-sorts nor
        rebuilds early, so every later list and summation order is the uninterrupted run's);
        the reference step dt0 of the adaptive control."""
        st, nl = self.state, self.nlist
        data: dict[str, Array] = {
            "dt0": np.array(self.dt0),
            "nlist.offsets": nl.offsets,
            "nlist.indices": nl.indices,
            "nlist.rebuilds": np.array(nl.rebuilds),
        }
        if nl.x_built is not None:
            data["nlist.x_built"] = nl.x_built
        data.update(st.checkpoint())
        return data

    def restore(self, data: dict[str, Array], path: str = "checkpoint") -> None:
        """Continue from :meth:`checkpoint`'s ``data`` (of this case: same particles, walls)."""
        st = self.state
        missing = [k for k in ("nlist.offsets", "nlist.indices", "nlist.x_built") if k not in data]
        if missing:
            raise InputError("restart", path, f"a complete fluid checkpoint (missing {missing})")
        new = st.from_checkpoint(data, "", path)
        nf = new.n_fluid
        # the wall rows never move: a checkpoint of another geometry shows here
        if not np.array_equal(new.x[nf:], st.x[st.n_fluid :]):
            raise InputError("restart", path, "a checkpoint of this case (the walls differ)")
        off, ind = data["nlist.offsets"], data["nlist.indices"]
        bad = off.shape != (new.x.shape[0] + 1,) or data["nlist.x_built"].shape != new.x[:nf].shape
        if bad or (ind.size and int(ind.max()) >= new.x.shape[0]):
            raise InputError("restart", path, "a checkpoint of this case (neighbour list)")
        nl = self.nlist
        nl.offsets, nl.indices = np.ascontiguousarray(off), np.ascontiguousarray(ind)
        nl.set_built(data["nlist.x_built"])
        nl.rebuilds = int(data["nlist.rebuilds"])
        self.state = new
        self.dt0 = self.checkpoint_step(data, "dt0", self.dt0, path, "first step",
                                        "the liquid, the spacing or dt")  # fmt: skip
        self._good = new.snapshot()

    # -- results ----------------------------------------------------------------------------
    def _domain(self) -> Array:
        """The fluid rows in the domain (not in an open boundary's buffer)."""
        st = self.state
        return np.flatnonzero(st.zone == 0) if self.model.open_boundaries else np.arange(st.n_fluid)

    def kinetic_energy(self) -> float:
        """Kinetic energy of the fluid in the domain [J] (per metre of depth in 2-D)."""
        rows = self._domain()
        v = self.state.v[rows]
        return float(0.5 * np.sum(self.state.mass[rows] * np.einsum("ij,ij->i", v, v)))

    def fluid_mass(self) -> float:
        """Mass of the fluid in the domain [kg] (per metre of depth in 2-D); with open
        boundaries it changes by what ``open_mass`` says entered."""
        return float(np.sum(self.state.mass[self._domain()]))

    def wall_forces(self) -> dict[str, Array]:
        """Force [N] (per metre of depth in 2-D) the fluid exerts on each wall, (dim,) by wall
        name, at the current state (:func:`~lagfsi.fluid.walls.wall_forces`)."""
        return wall_forces(self.model, self.state, self.nlist)

    def probe(self, points) -> dict[str, Array]:
        """Pressure p (n,) [Pa] and velocity v (n, dim) [m/s] at ``points`` (n, dim) [m]: the
        kernel-weighted (Shepard) averages over the fluid particles and the wall particles
        (whose pressure is the one extrapolated onto them) within 2h; NaN where none is."""
        m, st = self.model, self.state
        pts = np.asarray(points, float)
        if pts.ndim != 2 or pts.shape[1] != m.dim or not np.all(np.isfinite(pts)):
            raise InputError("probe.points", pts.shape, f"finite points of shape (n, {m.dim})")
        rows = np.concatenate([self._domain(), np.arange(st.n_fluid, st.x.shape[0])])
        vals = np.concatenate([st.p[rows][:, None], st.v[rows]], axis=1)
        out = np.full((pts.shape[0], 1 + m.dim), np.nan)
        vols = st.mass[rows] / st.rho[rows]
        kernel_fit(pts, pts, np.ascontiguousarray(st.x[rows]), vals, vols, m.h,
                   m.options.kernel_kind, 0, out)  # fmt: skip
        return {"p": out[:, 0], "v": out[:, 1:]}

    def open_mass(self) -> dict[str, float]:
        """Per open boundary, the net mass that has entered the domain through it [kg]."""
        return {b.name: float(m) for b, m in zip(self.model.open_boundaries,
                                                 self.state.open_mass, strict=True)}  # fmt: skip

    def fields(self) -> dict[str, Array]:
        """Per fluid particle, by id (:meth:`FluidState.fluid_fields`): x, v, rho, p, id, zone;
        and wall_p (n_wall,) [Pa]."""
        out = self.state.fluid_fields()
        out["wall_p"] = self.state.p[self.state.n_fluid :].copy()
        return out
