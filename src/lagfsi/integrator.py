"""The one place that orders a step: forces, kicks, drift, boundary conditions; the time step.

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

Stable step (validation.md §9): the solid alone has omega_max <= 2 c_P / dx (measured, see
MAX_COURANT); a rigid contact spring k_c on a particle of mass m adds at most k_c / m to
omega^2 (a diagonal stiffness), so dt = safety * 2 / sqrt((2 (c_P + |v|) / dx)^2 + k_c / m),
which is safety * dx / (c_P + |v|) without rigid bodies.
"""

from __future__ import annotations

import numpy as np

from . import boundary as bcs
from . import rigid as rb
from .contact import ContactList, contact_forces, rigid_contact_forces, rigid_reaction_sums
from .errors import InputError
from .model import Model
from .pair_bond import pair_bond_forces
from .solid import (
    STRAIN_KINDS,
    add_viscous_stress,
    correspondence_forces,
    displacement_gradient,
    stress_times_kinv,
)
from .state import State

Array = np.ndarray

#: Default Courant number: dt = DEFAULT_SAFETY * dx / c_P.
DEFAULT_SAFETY = 0.3
#: Largest Courant number accepted. The critical value 2/omega_max measured for the solid
#: options over 2-D and 3-D blocks is above 1.0 (tests/test_integrator.py).
MAX_COURANT = 0.8


def stable_time_step(model: Model, safety: float = DEFAULT_SAFETY, max_speed: float = 0.0) -> float:
    """dt = safety * 2 / sqrt((2 (c_P + |v|max) / dx)^2 + omega_c^2) [s] (module docstring).

    c_P = sqrt((lambda + 2G)/rho) of the fastest material (validation.md §9: the P-wave, not
    sqrt(E/rho), is the fastest wave); omega_c^2 = max k_c / m of the rigid contacts (0 if
    none, and then dt = safety * dx / (c_P + |v|max)).
    """
    c_p = max(m.p_wave_speed(model.plane) for m in model.materials)
    beta = model.options.viscosity  # damping at the top frequency lowers the critical step
    damped = np.sqrt(1.0 + beta * beta) - beta
    w2 = rb.contact_omega2(model)
    if w2 == 0.0:
        return damped * safety * model.dx / (c_p + max_speed)
    return damped * safety * 2.0 / np.sqrt((2.0 * (c_p + max_speed) / model.dx) ** 2 + w2)


class ForceEvaluator:
    """Evaluates every force on the particles, in a fixed order, into the state's work arrays."""

    def __init__(self, model: Model) -> None:
        self.model = model
        self.strain = STRAIN_KINDS[model.options.strain]
        self.contacts = ContactList(
            model.size, skin=0.5 * model.dx, bonds=(model.bond_offsets, model.bond_indices)
        )
        self.k_contact = model.contact_stiffness  # (N,) [N/m], computed once
        self.constant_ext = np.zeros((model.n, model.dim))
        for load in model.loads:
            np.add.at(self.constant_ext, load.idx, load.force)
        if model.body_accel.shape[0] == model.n:
            self.constant_ext += model.mass[:, None] * model.body_accel
        # rigid contact: half-sizes, normal penalties and per-body scratch (force, point), only
        # allocated with rigid bodies (56 bytes per particle in 3-D)
        scratch = model.n if model.rigid else 0
        self.r_c = 0.5 * model.size[:scratch]
        k_cube = model.p_modulus * model.size ** (model.dim - 2) * model.thickness
        self.k_n = [r.contact.stiffness * k_cube for r in model.rigid]
        self.f_body = np.zeros((scratch, model.dim))
        self.points = np.zeros((scratch, model.dim))
        self.rigid_touching = np.zeros(len(model.rigid), np.int64)
        #: (N, dim) [N] or None: a force from outside the solid model held fixed between calls,
        #: e.g. the fluid's interface force over a coupled sub-cycle (lagfsi.fsi)
        self.held_force: Array | None = None
        # Kelvin–Voigt damping: eta = beta dx / c_P [s] and the velocity-gradient work arrays
        beta = model.options.viscosity
        c_p = max(m.p_wave_speed(model.plane) for m in model.materials)
        self.eta = beta * model.dx / c_p
        shape = (model.n, model.dim, model.dim) if beta > 0 else (0, model.dim, model.dim)
        self.Hdot = np.zeros(shape)
        self.Mdot = np.zeros(shape)

    def bonded_forces(self, state: State) -> None:
        """The solid's internal forces between linked particles, into ``state.f_int``."""
        m = self.model
        if m.options.model == "correspondence":
            # the hourglass moment M is gathered into A's slot; the stress pass reads it there
            # and overwrites it with A (no P array: a state array less per particle)
            displacement_gradient(
                m.X, state.u, m.volume, m.bond_offsets, m.bond_indices, m.weight_table,
                m.weight_class, m.Kinv, m.E, state.H, state.A,
            )  # fmt: skip
            stress_times_kinv(
                state.H, m.Kinv, m.lam, m.G, self.strain, m.hourglass_moment,
                m.options.hourglass, state.A,
            )  # fmt: skip
            if self.eta > 0.0:
                # the velocity gradient by the same corrected sum (its hourglass part unused)
                displacement_gradient(
                    m.X, state.v, m.volume, m.bond_offsets, m.bond_indices, m.weight_table,
                    m.weight_class, m.Kinv, m.E, self.Hdot, self.Mdot,
                )  # fmt: skip
                add_viscous_stress(state.H, self.Hdot, m.Kinv, m.lam, m.G, self.eta, state.A)
            correspondence_forces(
                m.X,
                state.u,
                m.volume,
                m.bond_offsets,
                m.bond_indices,
                m.weight_table,
                m.weight_class,
                state.H,
                state.A,
                m.E,
                m.options.hourglass,
                state.f_int,
            )
        else:
            pair_bond_forces(
                m.X,
                state.u,
                m.volume,
                m.bond_offsets,
                m.bond_indices,
                m.pair_c,
                m.pair_beta,
                m.face_bond2,
                m.h,
                state.f_int,
            )

    def __call__(self, state: State) -> None:
        m = self.model
        # 1. bonded (linked) particles: the solid's internal forces
        self.bonded_forces(state)
        # 2. unlinked particles: repulsion on overlap only
        x = state.positions(m.X)
        self.contacts.update(x)
        state.f_contact[:] = 0.0
        contact_forces(
            x,
            m.size,
            self.k_contact,
            self.contacts.offsets,
            self.contacts.indices,
            m.bond_offsets,
            m.bond_indices,
            state.f_contact,
        )
        # 3. rigid bodies: penalty contact with the particles; the reaction on each body
        if m.rigid:
            self._rigid(state, x)
        # 4. external loads and body force
        state.f_ext[:] = self.constant_ext
        if self.held_force is not None:
            state.f_ext += self.held_force
        state.a[:] = state.force / m.mass[:, None]

    def _rigid(self, state: State, x: Array) -> None:
        m = self.model
        state.f_rigid[:] = 0.0
        friction = state.x_last.shape[0] == m.n
        x_last = state.x_last if friction else x
        for b, body in enumerate(m.rigid):
            c = body.contact
            mu = c.friction if friction else 0.0
            self.rigid_touching[b] = rigid_contact_forces(
                x, self.r_c, self.k_n[b], c.tangential_stiffness, mu, body.kind, body.params,
                body.members, body.bound, state.rb_x[b], state.rb_Q[b], x_last,
                state.rb_x_last[b], state.rb_Q_last[b], state.rb_slip[b], self.f_body,
                self.points,
            )  # fmt: skip
            # f_rigid += the body's forces; the reaction on the body, -sum f_i, and its torque
            rigid_reaction_sums(
                self.f_body, self.points, state.rb_x[b], state.f_rigid, state.rb_force[b],
                state.rb_torque[b],
            )  # fmt: skip
        if friction:
            state.x_last[:] = x
        state.rb_x_last[:] = state.rb_x
        state.rb_Q_last[:] = state.rb_Q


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
        mask[c.idx] |= c.mask
    return mask


def verlet_step(model: Model, state: State, forces: ForceEvaluator, dt: float, free: Array) -> None:
    """One kick-drift-kick step of size dt [s]; ``free`` is (N, dim) float 1/0 of free components."""
    state.v += 0.5 * dt * state.a * free
    rb.kick(model, state, 0.5 * dt)
    state.u += dt * state.v
    rb.drift(model, state, dt)
    state.t += dt
    state.step += 1
    rb.impose(model, state, state.t, dt)
    impose_kinematics(model, state, state.t)
    forces(state)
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
