"""The run loop every simulation shares: steps or an end time, checks on a cadence, the last
good state kept, and a rollback with a clear message when a step or a check fails.

A simulation (solid, fluid, coupled) derives from :class:`Stepper` and says how to take one
step (:meth:`Stepper.advance`), how large the next one is (:meth:`Stepper.step_size`), what
is wrong with its state (:meth:`Stepper.problem`), and how to keep and restore a good state
(:meth:`Stepper.keep_good`, :meth:`Stepper.restore_good`). :meth:`Stepper.run` is then the
same loop for all of them:

    until the goal: dt = step_size() (the last one cut to land on t_end if the step adapts)
                    advance(dt); every check_every steps: check, keep the state as good;
                    callback(sim) every ``every`` steps
    at the end:     a last check

A fixed-step simulation (``FIXED_STEP``) runs ceil((t_end - t) / dt) whole steps to an end
time instead. Any failure restores the last good state and raises a
:class:`~lagfsi.errors.SimulationError` saying where and why and the time it rolled back to.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, ClassVar

from ..errors import InputError, SimulationError


class Stepper:
    """Base of the simulations (module docstring). Subclasses set ``check_every`` and
    implement the hooks below; ``t`` [s] and ``step`` are the current time and step count."""

    #: True: the step size never changes, so a run to t_end is a known number of steps.
    FIXED_STEP: ClassVar[bool] = True
    check_every: int = 20

    # -- hooks --------------------------------------------------------------------------------
    @property
    def t(self) -> float:
        """Time [s]."""
        raise NotImplementedError

    @property
    def step(self) -> int:
        """Steps taken since t = 0."""
        raise NotImplementedError

    def step_size(self) -> float:
        """The next step [s]."""
        raise NotImplementedError

    def advance(self, dt: float, **options: Any) -> None:
        """One step of ``dt`` [s]; raises SimulationError if the step itself fails."""
        raise NotImplementedError

    def problem(self) -> str | None:
        """What is wrong with the state (non-finite, too fast, a leak...), or None."""
        raise NotImplementedError

    def final_problem(self) -> str | None:
        """What is wrong with the state at the end of a run (default: :meth:`problem`)."""
        return self.problem()

    def keep_good(self) -> None:
        """Keep the current state as the last good one."""
        raise NotImplementedError

    def restore_good(self) -> None:
        """Put the last good state back (and everything derived from it)."""
        raise NotImplementedError

    def step_failed(self, exc: SimulationError) -> str:
        """The message for a step that raised ``exc``."""
        return str(exc)

    def check_options(self, options: dict[str, Any]) -> None:
        """Refuse bad per-run options (e.g. a negative drag) with an InputError."""

    # -- the loop -----------------------------------------------------------------------------
    def run(
        self,
        steps: int | None = None,
        t_end: float | None = None,
        callback: Callable[[Any], None] | None = None,
        every: int = 1,
        **options: Any,
    ) -> None:
        """Advance by ``steps`` steps or to time ``t_end`` [s]; ``callback(sim)`` every
        ``every`` steps; ``options`` go to every :meth:`advance` (e.g. ``damping``)."""
        if (steps is None) == (t_end is None):
            raise InputError("run", (steps, t_end), "exactly one of steps or t_end")
        if steps is not None and (isinstance(steps, bool) or int(steps) != steps or steps < 0):
            raise InputError("steps", steps, "a number of steps >= 0")
        if t_end is not None:
            if not (isinstance(t_end, (int, float)) and math.isfinite(t_end) and t_end >= self.t):
                raise InputError("t_end", t_end, f"a time >= the current t = {self.t:g} s")
            if self.FIXED_STEP:
                steps, t_end = max(0, math.ceil((t_end - self.t) / self.step_size() - 1e-9)), None
        self.check_options(options)
        k = 0
        while True:
            if steps is not None and k >= steps:
                break
            if t_end is not None and self.t >= t_end * (1 - 1e-12):
                break
            dt = self.step_size()
            if t_end is not None:
                dt = min(dt, t_end - self.t)
            try:
                self.advance(dt, **options)
            except SimulationError as exc:
                self.fail(self.step_failed(exc))
            k += 1
            if k % self.check_every == 0:
                self.check()
            if callback is not None and k % every == 0:
                callback(self)
        problem = self.final_problem()
        if problem is not None:
            self.fail(problem)
        self.keep_good()

    def check(self) -> None:
        """Check the state; keep it as good, or roll back and raise."""
        problem = self.problem()
        if problem is not None:
            self.fail(problem)
        self.keep_good()

    @staticmethod
    def checkpoint_step(data: dict, key: str, mine: float, path: str, what: str, why: str) -> float:
        """The step [s] a checkpoint ``data`` stored under ``key``, if it is this case's
        ``mine`` (to 1e-12); else an InputError naming ``restart`` that says which ``what``
        differs and ``why`` it would."""
        saved = float(data.get(key, math.nan))
        if not math.isclose(saved, mine, rel_tol=1e-12):
            raise InputError(
                "restart", path, f"a checkpoint of this case (its {what} {saved:.6g} s is not "
                f"this case's {mine:.6g} s: {why} differ)",
            )  # fmt: skip
        return saved

    def fail(self, message: str) -> None:
        """Roll back to the last good state and raise SimulationError with ``message``."""
        self.restore_good()
        raise SimulationError(message + f". State rolled back to t = {self.t:.6g} s.")
