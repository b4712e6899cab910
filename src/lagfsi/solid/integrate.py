"""The one place that orders a solid step: kicks, drift, boundary conditions, forces; the time
step; dynamic relaxation.

Explicit velocity Verlet (kick-drift-kick; e.g. Allen & Tildesley, *Computer Simulation of
Liquids*, §3.2), rigid bodies alongside the particles:
    v <- v + dt/2 a;  free rigid bodies: V, w kicked by dt/2 (contact force, gravity);
    u <- u + dt v;    free rigid bodies drift, prescribed ones move to their pose at t + dt;
    impose kinematic conditions at t + dt;
    a <- f(u)/m (bonds, unlinked contact, rigid contact, loads);
    v <- v + dt/2 a;  free rigid bodies kicked by dt/2.
Dynamic relaxation for quasi-static solves (Underwood 1983; adaptive damping of Kilic &
Madenci 2010, Theor. Appl. Fract. Mech. 53:194):
    v^{n+1/2} = ((2 - c dt) v^{n-1/2} + 2 dt a^n)/(2 + c dt),  u^{n+1} = u^n + dt v^{n+1/2},
    c = 2 sqrt(du^T K_loc du / du^T du) = 2 sqrt(-du . (a^n - a^{n-1}) / du . du),
    K_loc,i = -(a_i^n - a_i^{n-1})/(dt v_i^{n-1/2}),  du = dt v^{n-1/2} (the last increment),
with real masses and the stable step, over the free components only; rigid bodies are held
(at their final prescribed displacement) during a relaxation. Kilic & Madenci weight the
Rayleigh quotient by the total displacement u; we weight it by the increment du. The two
agree on the bar cases (same iteration counts), but with a stiff contact penalty the particle
pressed by a rigid body has a large local stiffness *and* the largest u, so the u-weighted
estimate overdamps the slow modes (Hertz plate, 100 x 50: 36,000 iterations against 2,000).

Stable step (docs/validation.md §9): the solid alone has omega_max <= 2 c_P / dx (measured, see
MAX_COURANT); a rigid contact spring k_c on a particle of mass m adds at most k_c / m to
omega^2 (a diagonal stiffness), so dt = safety * 2 / sqrt((2 (c_P + |v|) / dx)^2 + k_c / m),
which is safety * dx / (c_P + |v|) without rigid bodies.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from . import conditions as bcs
from . import rigid_motion as rb
from .forces import ForceEvaluator
from .model import Model
from .state import State

Array = np.ndarray

#: Default Courant number: dt = DEFAULT_SAFETY * dx / c_P.
DEFAULT_SAFETY = 0.3
#: Largest Courant number accepted as input. The critical value 2/omega_max measured for the
#: solid options over 2-D and 3-D blocks is 1.07-1.19 (tests/solid/test_integrate.py).
MAX_COURANT = 0.8
#: The Courant number a running check holds the step to, at the particles' current speeds:
#: above MAX_COURANT (so that a run started at the input limit can move: dt = 0.8 dx/c_P
#: passes until a particle reaches c_P/4) and below the measured critical value.
CHECK_COURANT = 1.0


def contact_omega2(model: Model) -> float:
    """Largest contact frequency squared max_b,i k_c,i / m_i [1/s^2] the rigid bodies add
    (the larger of the normal and, with friction, the tangential spring); 0 if none."""
    if not model.rigid:
        return 0.0
    k_cube = model.p_modulus * model.size ** (model.dim - 2) * model.thickness
    per_mass = float(np.max(k_cube / model.mass))
    worst = 0.0
    for body in model.rigid:
        c = body.contact
        ratio = max(1.0, c.tangential_stiffness) if c.friction > 0 else 1.0
        worst = max(worst, c.stiffness * ratio)
    return worst * per_mass


def stable_time_step(model: Model, safety: float = DEFAULT_SAFETY, max_speed: float = 0.0) -> float:
    """dt = safety * 2 / sqrt((2 (c_P + |v|max) / dx)^2 + omega_c^2) [s] (module docstring).

    c_P = sqrt((lambda + 2G)/rho) of the fastest material (docs/validation.md §9: the P-wave, not
    sqrt(E/rho), is the fastest wave); omega_c^2 = max k_c / m of the rigid contacts (0 if
    none, and then dt = safety * dx / (c_P + |v|max)).
    """
    c_p = max(m.p_wave_speed(model.plane) for m in model.materials)
    beta = model.options.viscosity  # damping at the top frequency lowers the critical step
    damped = np.sqrt(1.0 + beta * beta) - beta
    w2 = contact_omega2(model)
    if w2 == 0.0:
        return damped * safety * model.dx / (c_p + max_speed)
    return damped * safety * 2.0 / np.sqrt((2.0 * (c_p + max_speed) / model.dx) ** 2 + w2)


def impose_kinematics(model: Model, state: State, t: float, static: bool = False) -> None:
    """Set prescribed displacement/velocity components at time t (final values if static)."""
    for c in model.constraints:
        if c.kind == "displacement":
            r = 1.0 if static else bcs.ramp(t, c.ramp_time)
            rr = 0.0 if static else bcs.ramp_rate(t, c.ramp_time)
            uu = state.u[c.idx]
            vv = state.v[c.idx]
            state.u[c.idx] = np.where(c.mask, r * c.target, uu)
            state.v[c.idx] = np.where(c.mask, rr * c.target, vv)
        else:
            vv = state.v[c.idx]
            state.v[c.idx] = np.where(c.mask, c.target, vv)


def constrained_mask(model: Model) -> Array:
    """(N, dim) bool: components prescribed by some kinematic condition."""
    mask = np.zeros((model.n, model.dim), bool)
    for c in model.constraints:
        mask[c.idx] |= c.mask if c.mirror is None else True  # a ghost follows its mirror
    return mask


def verlet_step(
    model: Model,
    state: State,
    forces: ForceEvaluator,
    dt: float,
    free: Array,
    external: Array | None = None,
) -> None:
    """One kick-drift-kick step of size dt [s]; ``free`` is (N, dim) float 1/0 of free
    components; ``external`` (N, dim) [N] a force from outside the solid held over the step
    (see :class:`~lagfsi.solid.forces.ForceEvaluator`)."""
    state.v += 0.5 * dt * state.a * free
    rb.kick(model, state, 0.5 * dt)
    state.u += dt * state.v
    rb.drift(model, state, dt)
    state.t += dt
    state.step += 1
    rb.impose(model, state, state.t, dt)
    impose_kinematics(model, state, state.t)
    forces(state, external)
    state.v += 0.5 * dt * state.a * free
    rb.kick(model, state, 0.5 * dt)


class Relaxation:
    """Adaptive dynamic relaxation (see module docstring); one :meth:`step` per iteration."""

    def __init__(
        self,
        model: Model,
        state: State,
        forces: ForceEvaluator,
        dt: float,
        free: Array,
        rigid_displacement: dict | None = None,
    ) -> None:
        self.model, self.state, self.forces, self.dt, self.free = model, state, forces, dt, free
        rb.hold_static(model, state, rigid_displacement)
        impose_kinematics(model, state, 0.0, static=True)
        state.v[:] = 0.0
        forces(state)
        self.a_old = state.a * free
        state.v[:] = 0.5 * dt * self.a_old  # v^{1/2}
        self.c = 0.0

    def step(self) -> None:
        s, dt, free = self.state, self.dt, self.free
        v_half = s.v.copy()
        s.u += dt * s.v * free
        s.step += 1
        self.forces(s)
        a = s.a * free
        du = dt * v_half * free
        uu = float(np.sum(du * du))
        uku = -float(np.sum((a - self.a_old) * du))  # du^T K_loc du without dividing by v
        self.c = 2.0 * np.sqrt(uku / uu) if uu > 0 and uku > 0 else 0.0
        self.c = min(self.c, 1.9 / dt)  # keep (2 - c dt) > 0
        s.v[:] = ((2.0 - self.c * dt) * v_half + 2.0 * dt * a) / (2.0 + self.c * dt)
        self.a_old = a


def check_dt(model: Model, dt: float | None, safety: float) -> float:
    """The step to use: the stable step ``safety * dx / c_P``, or ``dt`` [s] if given.

    A ``dt`` above ``MAX_COURANT * dx / c_P`` is refused with an InputError.
    """
    if not (0 < safety <= MAX_COURANT):
        raise InputError("safety", safety, f"a Courant number in (0, {MAX_COURANT}]")
    if dt is None:
        return stable_time_step(model, safety)
    limit = stable_time_step(model, MAX_COURANT)
    if not (isinstance(dt, (int, float)) and dt > 0 and np.isfinite(dt)):
        raise InputError("dt", dt, "a time step > 0 s")
    if dt > limit:
        raise InputError(
            "dt", dt, f"a time step <= the stable step {limit:.4g} s ({MAX_COURANT} dx / c_P)"
        )
    return float(dt)
