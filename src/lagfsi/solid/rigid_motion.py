"""Rigid bodies in a run: their poses at t = 0, prescribed motion, the velocity-Verlet kick
and drift of free bodies, and the held pose of a quasi-static solve.

The static description of each body is a :class:`~lagfsi.solid.rigid.RigidBody` in the
model; its pose and velocities are the ``rb_*`` arrays of the :class:`~lagfsi.solid.state.State`
(frames and conventions: :mod:`lagfsi.solid.rigid`). Units SI.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError
from . import conditions as bcs
from .model import Model
from .rigid import Path, _vec
from .state import State

Array = np.ndarray


def init_state(model: Model, state: State) -> None:
    """Put every rigid body at its t = 0 pose, with a free body's initial velocities."""
    for b, body in enumerate(model.rigid):
        state.rb_x[b] = body.x0
        state.rb_Q[b] = np.eye(model.dim)
        state.rb_v[b] = 0.0
        state.rb_w[b] = 0.0
        if body.free:
            if body.motion.velocity is not None:
                state.rb_v[b] = body.motion.velocity
            w = body.motion.angular_velocity
            if w is not None:
                state.rb_w[b] = (0.0, 0.0, w) if model.dim == 2 else w
    state.rb_x_last[:] = state.rb_x
    state.rb_Q_last[:] = state.rb_Q
    if state.x_last.shape[0] == model.n:  # friction: increments count from here
        state.x_last[:] = model.X + state.u


def _path(value: Path, t: float, ramp_time: float) -> tuple[Array, Array]:
    """(value at t, its ramp factor's rate times the value) for a vector or callable path."""
    if callable(value):
        return np.asarray(value(t), float), np.zeros(0)
    v = np.asarray(value, float)
    return bcs.ramp(t, ramp_time) * v, bcs.ramp_rate(t, ramp_time) * v


def impose(model: Model, state: State, t: float, dt: float) -> None:
    """Move the prescribed bodies to their pose at time t [s] (``dt``: the step just taken)."""
    for b, body in enumerate(model.rigid):
        m = body.motion
        if body.free:
            continue
        old = state.rb_x[b].copy()
        if m.displacement is not None:
            d, rate = _path(m.displacement, t, m.ramp_time)
            state.rb_x[b] = body.x0 + d
            if rate.size:
                state.rb_v[b] = rate
            else:  # a callable path: the velocity is the backward difference over the step
                state.rb_v[b] = (state.rb_x[b] - old) / dt if dt > 0 else 0.0
        elif m.velocity is not None:
            # midpoint rule: exact for a velocity linear in time
            v_mid, _ = _path(m.velocity, t - 0.5 * dt, m.ramp_time)
            state.rb_x[b] = old + dt * v_mid
            state.rb_v[b], _ = _path(m.velocity, t, m.ramp_time)


def hold_static(model: Model, state: State, displacement: dict | None = None) -> None:
    """Pose for a quasi-static solve: prescribed bodies at their final displacement, or at
    ``displacement[name]`` [m] if given; velocity-driven bodies where they are now.

    Free bodies are refused: they are not held, so a static solve would not be defined.
    """
    override = dict(displacement or {})
    names = [b.name for b in model.rigid]
    for key in override:
        if key not in names:
            raise InputError("rigid_displacement", key, f"a rigid body name, one of {names}")
    for b, body in enumerate(model.rigid):
        if body.free:
            raise InputError(
                f"rigid[{body.name}].motion",
                "Free",
                "prescribed motion in a static solve (a free body needs a dynamic run)",
            )
        m = body.motion
        if body.name in override:
            d = _vec(f"rigid_displacement[{body.name}]", override[body.name], model.dim)
            state.rb_x[b] = body.x0 + d
        elif m.displacement is not None:
            final = m.displacement
            if callable(final):
                raise InputError(
                    f"rigid[{body.name}].displacement",
                    "a callable",
                    "a vector (its final value is held), or rigid_displacement in solve_static",
                )
            state.rb_x[b] = body.x0 + np.asarray(final, float)
        state.rb_v[b] = 0.0
        state.rb_w[b] = 0.0
    # the jump to the held pose is not a slip: friction increments count from here
    state.rb_x_last[:] = state.rb_x
    state.rb_Q_last[:] = state.rb_Q
    if state.x_last.shape[0] == model.n:
        state.x_last[:] = model.X + state.u


def kick(model: Model, state: State, h: float) -> None:
    """Half-kick the free bodies' velocities over ``h`` [s] with the contact force and gravity.

    Translation v += h (F / m + g). Rotation: angular momentum L = Q I Q^T w += h T, then
    w = Q I^-1 Q^T L (world frame; in 2-D the z components).
    """
    for b, body in enumerate(model.rigid):
        if not body.free:
            continue
        g = np.zeros(model.dim) if body.motion.gravity is None else body.motion.gravity
        state.rb_v[b] += h * (state.rb_force[b] / body.mass + np.asarray(g, float))
        if model.dim == 2:
            state.rb_w[b, 2] += h * state.rb_torque[b, 2] / body.inertia[2, 2]
        else:
            Q = state.rb_Q[b]
            I_w = Q @ body.inertia @ Q.T
            L = I_w @ state.rb_w[b] + h * state.rb_torque[b]
            state.rb_w[b] = np.linalg.solve(I_w, L)


def drift(model: Model, state: State, dt: float) -> None:
    """Advance the free bodies' poses over ``dt`` [s]: x += dt v, Q <- exp(dt [w]x) Q.

    In 3-D the angular momentum L = Q I Q^T w is carried through the rotation unchanged (no
    torque acts during the drift) and w recomputed from it, so L is conserved to round-off.
    """
    for b, body in enumerate(model.rigid):
        if not body.free:
            continue
        state.rb_x[b] += dt * state.rb_v[b]
        Q = state.rb_Q[b]
        Q_new = _rotation(dt * state.rb_w[b], model.dim) @ Q
        if model.dim == 3:
            L = Q @ body.inertia @ Q.T @ state.rb_w[b]
            state.rb_w[b] = Q_new @ np.linalg.solve(body.inertia, Q_new.T @ L)
        state.rb_Q[b] = Q_new


def _rotation(theta: Array, dim: int) -> Array:
    """Rotation by the vector ``theta`` [rad] (Rodrigues); in 2-D by its z component."""
    if dim == 2:
        c, s = math.cos(theta[2]), math.sin(theta[2])
        return np.array([[c, -s], [s, c]])
    angle = float(np.linalg.norm(theta))
    if angle == 0.0:
        return np.eye(3)
    k = theta / angle
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * (K @ K)
