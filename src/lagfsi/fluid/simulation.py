"""Running an SPH fluid: :class:`FluidSimulation`, the run loop with the time-step control and
the blow-up and leak checks, rolling back to the last good state on failure. One step is
:func:`lagfsi.fluid.step.fluid_step`. SI units.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from ..errors import InputError, SimulationError
from .model import FluidModel, FluidState
from .step import (
    VerletList,
    _extremes,
    check_leaks,
    fluid_rates,
    fluid_state_problem,
    fluid_step,
    time_step_limits,
)

Array = np.ndarray


class FluidSimulation:
    """A fluid model and its evolving state.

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
        fluid_rates(model, self.state, self.nlist)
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

    def step_size(self) -> float:
        """The next step [s]: the fixed one, or the current minimum of the limits."""
        if self.fixed_dt is not None:
            return self.dt0
        dt = time_step_limits(self.model, self.state)["dt"]
        if dt < self.MIN_DT_RATIO * self.dt0:
            _, a2, ia, _ = _extremes(self.state.v, self.state.a, self.state.rho, self.model.n_fluid)
            self._fail(
                f"the time step collapsed to {dt:.3g} s (from {self.dt0:.3g} s) at t = "
                f"{self.state.t:.6g} s: particle {int(self.state.ids[ia])} at "
                f"{self.state.x[ia].tolist()} has |a| = {math.sqrt(a2):.3g} m/s^2; the run has "
                "most likely gone unstable"
            )
        return dt

    def run(
        self,
        t_end: float | None = None,
        steps: int | None = None,
        damping: float = 0.0,
        callback: Callable[[FluidSimulation], None] | None = None,
        every: int = 1,
    ) -> FluidState:
        """Advance to time ``t_end`` [s] (the last step lands on it) or by ``steps`` steps;
        ``damping`` [1/s] an artificial drag for settling; ``callback(sim)`` every ``every``."""
        if (steps is None) == (t_end is None):
            raise InputError("run", (t_end, steps), "exactly one of t_end or steps")
        if steps is not None and (int(steps) != steps or steps < 0):
            raise InputError("steps", steps, "a number of steps >= 0")
        if t_end is not None and not (np.isfinite(t_end) and t_end >= self.state.t):
            raise InputError("t_end", t_end, f"a time >= the current t = {self.state.t:g} s")
        damping = float(damping)
        if not (np.isfinite(damping) and damping >= 0):
            raise InputError("damping", damping, "a drag rate >= 0 (1/s)")
        k = 0
        while True:
            if steps is not None and k >= steps:
                break
            if t_end is not None and self.state.t >= t_end * (1 - 1e-12):
                break
            dt = self.step_size()
            if t_end is not None:
                dt = min(dt, t_end - self.state.t)
            try:
                fluid_step(self.model, self.state, self.nlist, dt, damping)
            except SimulationError as exc:
                self._fail(str(exc))
            k += 1
            if k % self.check_every == 0:
                self._check()
            if callback is not None and k % every == 0:
                callback(self)
        try:
            check_leaks(self.model, self.state)
        except SimulationError as exc:
            self._fail(str(exc))
        self._check()
        return self.state

    def _check(self) -> None:
        problem = fluid_state_problem(self.model, self.state, self.MAX_MACH)
        if problem is not None:
            self._fail(problem)
        self._good = self.state.snapshot(into=self._good)

    def _fail(self, message: str) -> None:
        self.state = self._good.restored()
        try:
            self.nlist.update(self.state, force=True)
        except SimulationError:
            pass  # the good state is kept as it is; the message below says what went wrong
        raise SimulationError(message + f". State rolled back to t = {self.state.t:.6g} s.")

    # -- results ----------------------------------------------------------------------------
    def kinetic_energy(self) -> float:
        """Total kinetic energy of the fluid [J] (per metre of depth in 2-D)."""
        nf = self.model.n_fluid
        v = self.state.v[:nf]
        return float(0.5 * np.sum(self.state.mass[:nf] * np.einsum("ij,ij->i", v, v)))

    def fluid_mass(self) -> float:
        """Total fluid mass [kg] (per metre of depth in 2-D)."""
        return float(np.sum(self.state.mass[: self.model.n_fluid]))

    def fields(self) -> dict[str, Array]:
        """Per fluid particle, in the builder's order: x, v, rho, p; and wall_p (n_wall,) [Pa]."""
        out = self.state.fluid_fields()
        out["wall_p"] = self.state.p[self.model.n_fluid :].copy()
        return out
