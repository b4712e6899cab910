"""Walls for the SPH fluid: Adami wall particles, the paper's Lennard-Jones wall, leak detection.

**Adami, Hu & Adams 2012** (J. Comput. Phys. 231:7057, eqs. 22-28): fixed wall particles w,
several layers deep (as deep as the kernel support), take part in the fluid's SPH sums with a
pressure extrapolated from the fluid particles f around them,

    p_w = [ sum_f p_f W_wf + (g - a_w) . sum_f rho_f (x_w - x_f) W_wf ] / sum_f W_wf,

a density from the inverse EOS, rho_w = rho(p_w), and, for no slip, the velocity
v~_w = 2 v_w - sum_f v_f W_wf / sum_f W_wf in the viscous terms (free slip omits them).
A wall particle with no fluid neighbour gets p_w = p_background and v~_w = v_w.

**Lennard-Jones wall** (seed eq. 7; Monaghan 1994, J. Comput. Phys. 110:399): wall particles
are not SPH particles; a fluid particle i closer than r0 to a wall particle w is pushed off it
with the acceleration

    a_i = D [ (r0/r)^12 - (r0/r)^4 ] x_iw / r^2,    r = |x_iw| < r0   (0 beyond r0),

D [m^2/s^2] "proportional to the velocity squared" (default c0^2), r0 the wall spacing.

**Wall guard** (with Adami walls; FluidOptions.wall_guard): a fluid particle i closer than
r_g = sqrt(dim) dx / 2 to a fixed wall particle w is pushed off it with

    a_i += [ omega^2 (r_g - r) + omega max(0, -(v_i - v_w) . n) ] n,   n = x_iw / r,
    omega = c0 / h.

r_g is the distance from the centre of a gap of the wall lattice, on the wall's face, to its
nearest wall particles: a particle that reaches the face anywhere is caught, while the fluid's
first row (dx from the wall's first row) stays out of reach. Why it is needed: where the fluid
rows are disordered (a pool formed by a splash), a particle can settle into a gap between two
wall particles, and as it sinks towards their level the extrapolated wall pressure's push
on it peaks (~200 m/s^2 under a 7 cm pool, 0.3 dx past the face) and then falls, as the
nearest wall particles' pushes turn sideways (tests/test_wall_guard.py). Without the guard
one such particle sank dx/2 past the face in the elastic gate run (`lagfsi validate gate`,
t = 0.335 s, 7 cm under water); with it the deepest fluid particle of that run after
t = 0.2 s stays 0.006 dx past the face. In the dam break (a / dx = 25, to T = 3)
the front's tip reaches 0.50 dx from a wall particle without it, 0.65 dx with it (it acts in
71 of 3039 steps, on one particle; Z moves by < 1e-3). The spring is as stiff as the
fluid's own sound speed makes it over one smoothing length: holding that particle's share of
the pool needs ~0.004 dx of overlap, and a particle that hits at 0.1 c0 stops within 0.15 dx.
With the acoustic step dt = cfl h / c0, omega dt = cfl <= 0.5 per contact, inside the
explicit limit of 2 for the up to 2^(dim-1) contacts of a gap. The damping term (half of
critical) acts on approach only.

**Leaks**: a fluid particle deeper than dx/2 inside the material of the walls (past the first
layer of wall particles: inside the walls' shapes and their particles' cells, dx/2 deep along
every axis and every diagonal) has crossed the wall. :func:`find_leaks` lists them; the
simulation stops on the first one.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..core import kernel_grad_factor, kernel_sigma, kernel_w, periods, row_point, separation
from ..errors import InputError
from .liquid import eos_density, volumes
from .sph import ETA2_ARTIFICIAL, ETA2_LAMINAR

Array = np.ndarray

LJ_M = 12  # the paper's exponents (eq. 7)
LJ_N = 4


@nb.njit(parallel=True, cache=True)
def adami_wall_state(
    nf,
    x,
    v,
    rho,
    p,
    offsets,
    indices,
    period,
    kind,
    h,
    gravity,
    wall_acc,
    no_slip,
    rho0,
    K,
    gamma,
    p_b,
    eos_kind,
    vt_wall,
):
    """Fill the wall rows (index >= nf) of ``p`` [Pa] and ``rho`` [kg/m^3], and ``vt_wall``
    (N - nf, dim) [m/s], from the fluid around each wall particle (module docstring).

    ``v`` wall rows hold the walls' own velocities, ``wall_acc`` (N - nf, dim) their
    accelerations [m/s^2]; ``gravity`` (dim,) the body-force acceleration.
    """
    n, dim = x.shape
    r2max = 4.0 * h * h
    p0, p1, p2 = periods(period, dim)
    for w in nb.prange(n - nf):
        i = nf + w
        xi0, xi1, xi2 = row_point(x, i, dim)
        sw = 0.0
        sp = 0.0
        s0 = s1 = s2 = 0.0
        q0 = q1 = q2 = 0.0
        for k in range(offsets[i], offsets[i + 1]):
            j = indices[k]
            if j >= nf:
                break  # sorted rows: the rest are walls
            d0, d1, d2 = separation(xi0, xi1, xi2, x, j, p0, p1, p2, dim)
            r2 = d0 * d0 + d1 * d1 + d2 * d2
            if r2 >= r2max:
                continue
            wk = kernel_w(kind, math.sqrt(r2), h, dim)
            sw += wk
            sp += p[j] * wk
            rw = rho[j] * wk
            s0 += rw * d0
            s1 += rw * d1
            s2 += rw * d2
            q0 += v[j, 0] * wk
            q1 += v[j, 1] * wk
            if dim == 3:
                q2 += v[j, 2] * wk
        if sw > 0.0:
            ga = (gravity[0] - wall_acc[w, 0]) * s0 + (gravity[1] - wall_acc[w, 1]) * s1
            if dim == 3:
                ga += (gravity[2] - wall_acc[w, 2]) * s2
            pw = (sp + ga) / sw
            q0 /= sw
            q1 /= sw
            q2 /= sw
        else:
            pw = p_b
            q0 = v[i, 0]
            q1 = v[i, 1]
            q2 = v[i, 2] if dim == 3 else 0.0
        p[i] = pw
        rho[i] = eos_density(pw, rho0, K, gamma, p_b, eos_kind)
        if no_slip:
            vt_wall[w, 0] = 2.0 * v[i, 0] - q0
            vt_wall[w, 1] = 2.0 * v[i, 1] - q1
            if dim == 3:
                vt_wall[w, 2] = 2.0 * v[i, 2] - q2
        else:
            for a in range(dim):
                vt_wall[w, a] = v[i, a]


@nb.njit(cache=True, inline="always")
def lj_factor(r2: float, r0: float, D: float) -> float:
    """D [(r0/r)^12 - (r0/r)^4] / r^2 [1/s^2]: times x_iw gives eq. 7's acceleration."""
    if r2 >= r0 * r0 or r2 == 0.0:
        return 0.0
    q2 = r0 * r0 / r2
    q4 = q2 * q2
    return D * (q4 * q4 * q4 - q4) / r2


@nb.njit(parallel=True, cache=True)
def lj_wall_forces(nf, x, offsets, indices, period, D, r0, dvdt):
    """Add the Lennard-Jones wall acceleration (module docstring) to ``dvdt`` (nf, dim) [m/s^2].

    Rows are sorted ascending, so the wall neighbours (index >= nf) are read from the row's end.
    """
    dim = x.shape[1]
    p0, p1, p2 = periods(period, dim)
    for i in nb.prange(nf):
        xi0, xi1, xi2 = row_point(x, i, dim)
        a0 = a1 = a2 = 0.0
        for k in range(offsets[i + 1] - 1, offsets[i] - 1, -1):
            j = indices[k]
            if j < nf:
                break
            d0, d1, d2 = separation(xi0, xi1, xi2, x, j, p0, p1, p2, dim)
            fac = lj_factor(d0 * d0 + d1 * d1 + d2 * d2, r0, D)
            a0 += fac * d0
            a1 += fac * d1
            a2 += fac * d2
        dvdt[i, 0] += a0
        dvdt[i, 1] += a1
        if dim == 3:
            dvdt[i, 2] += a2


@nb.njit(cache=True, inline="always")
def _guard_push(d0, d1, d2, v, i, j, dim, r_guard, omega):
    """The guard's acceleration of fluid row i from wall row j over their separation d = x_i -
    x_j [m], as a factor of d [1/s^2]: (omega^2 (r_g - r) + omega max(approach speed, 0)) / r
    within r_g, else 0 (module docstring)."""
    r2 = d0 * d0 + d1 * d1 + d2 * d2
    if r2 >= r_guard * r_guard or r2 == 0.0:
        return 0.0
    r = math.sqrt(r2)
    u0 = v[i, 0] - v[j, 0]
    u1 = v[i, 1] - v[j, 1]
    u2 = (v[i, 2] - v[j, 2]) if dim == 3 else 0.0
    approach = -(u0 * d0 + u1 * d1 + u2 * d2) / r
    return (omega * omega * (r_guard - r) + omega * max(approach, 0.0)) / r


@nb.njit(parallel=True, cache=True)
def wall_guard_forces(nf, end, x, v, offsets, indices, period, r_guard, omega, dvdt):
    """Add the wall guard's acceleration (module docstring) to ``dvdt`` (nf, dim) [m/s^2].

    Guarded rows: the wall rows nf <= j < ``end`` (the fixed walls; an FSI solid's rows come
    after them and are guarded only with ``CouplingOptions.guard_solid``, whose reaction is
    :func:`guard_reaction`). ``r_guard`` [m], ``omega`` [1/s]; x, v (N, dim) [m, m/s].
    Rows are sorted ascending, so the wall neighbours are read from the row's end.
    """
    dim = x.shape[1]
    p0, p1, p2 = periods(period, dim)
    for i in nb.prange(nf):
        xi0, xi1, xi2 = row_point(x, i, dim)
        a0 = a1 = a2 = 0.0
        for k in range(offsets[i + 1] - 1, offsets[i] - 1, -1):
            j = indices[k]
            if j < nf:
                break
            if j >= end:
                continue
            d0, d1, d2 = separation(xi0, xi1, xi2, x, j, p0, p1, p2, dim)
            mag = _guard_push(d0, d1, d2, v, i, j, dim, r_guard, omega)
            a0 += mag * d0
            a1 += mag * d1
            a2 += mag * d2
        dvdt[i, 0] += a0
        dvdt[i, 1] += a1
        if dim == 3:
            dvdt[i, 2] += a2


@nb.njit(parallel=True, cache=True)
def guard_reaction(nf, first, x, v, m, offsets, indices, period, r_guard, omega, out):
    """The reaction [N] on the wall rows ``first``..N-1 of the wall guard's push on their fluid
    neighbours (rows < nf): minus m_i times :func:`wall_guard_forces`'s pair term, with the
    same arithmetic, so that the two cancel to round-off. ``out`` (N - first, dim)."""
    n, dim = x.shape
    p0, p1, p2 = periods(period, dim)
    for w in nb.prange(n - first):
        j = first + w
        f0 = f1 = f2 = 0.0
        for k in range(offsets[j], offsets[j + 1]):
            i = indices[k]
            if i >= nf:
                break  # sorted rows: only walls follow
            xi0, xi1, xi2 = row_point(x, i, dim)
            d0, d1, d2 = separation(xi0, xi1, xi2, x, j, p0, p1, p2, dim)
            mag = _guard_push(d0, d1, d2, v, i, j, dim, r_guard, omega)
            f0 -= m[i] * (mag * d0)
            f1 -= m[i] * (mag * d1)
            f2 -= m[i] * (mag * d2)
        out[w, 0] += f0
        out[w, 1] += f1
        if dim == 3:
            out[w, 2] += f2


def find_leaks(x_fluid: Array, shapes: list, depth: float = 0.0, wall_x: Array | None = None,
               dx: float = 0.0, period: Array | None = None) -> tuple[Array, Array]:  # fmt: skip
    """Fluid particles that have crossed into a wall: (particle indices (k,), shape index (k,)).

    ``x_fluid`` (n, dim) [m]; ``shapes`` the walls' geometry shapes (``contains``). A particle
    counts when it, and the points ``depth`` [m] away from it along each axis and each diagonal
    (:func:`_probe_steps`), all lie in the walls' material: it is at least ``depth`` past a
    wall face. With ``depth`` = dx/2 that is past the first layer of wall-particle centres,
    where no fluid particle sits in a sound run (an impact may push one closer to a face than
    dx/2). The material is the union of the
    shapes and, if ``wall_x`` (n_wall, dim) [m] is given, also the union of the wall
    particles' cells (cubes of side ``dx`` [m], minimum image along the axes where ``period``
    > 0): a curved wall on the lattice is a staircase of cells, and a particle in one of its
    notches, inside the shape but in no cell, has not crossed the particles that are the wall.
    """
    n, dim = x_fluid.shape
    hits = np.full(n, -1, np.int64)
    for s, shape in enumerate(shapes):
        inside = shape.contains(x_fluid) & (hits < 0)
        hits[inside] = s
    idx = np.flatnonzero(hits >= 0)
    if depth > 0.0 and idx.size:
        deep = np.ones(idx.size, bool) if wall_x is None else _in_cells(x_fluid[idx], wall_x,
                                                                         dx, period)  # fmt: skip
        for step in _probe_steps(dim, depth):
            probe = x_fluid[idx] + step
            in_any = np.zeros(idx.size, bool)
            for shape in shapes:
                in_any |= shape.contains(probe)
            if wall_x is not None:
                in_any &= _in_cells(probe, wall_x, dx, period)
            deep &= in_any
        idx = idx[deep]
    return idx, hits[idx]


def _probe_steps(dim: int, depth: float) -> Array:
    """(2 dim + 2^dim, dim) [m]: the steps from a particle to the points :func:`find_leaks`
    tests, ``depth`` along each axis both ways and along each diagonal. The diagonals matter
    at a staircase's L-shaped notch: at its inner corner a particle touches three cells, and
    each axis probe lands in one of them, but the diagonal one lands in the notch."""
    axes = np.concatenate([np.eye(dim), -np.eye(dim)])
    diagonals = np.array(np.meshgrid(*[[-1.0, 1.0]] * dim)).reshape(dim, -1).T / math.sqrt(dim)
    return depth * np.concatenate([axes, diagonals])


def _in_cells(p: Array, wall_x: Array, dx: float, period: Array | None) -> Array:
    """(k,) bool: whether each point of ``p`` (k, dim) lies in the cell (side dx) of a wall
    particle of ``wall_x``; brute force in chunks (called only for the few points in a wall)."""
    out = np.zeros(p.shape[0], bool)
    chunk = max(1, 2_000_000 // max(1, wall_x.size))
    for s in range(0, p.shape[0], chunk):
        d = np.abs(p[s : s + chunk, None, :] - wall_x[None, :, :])
        if period is not None and np.any(period > 0):
            per = period > 0
            d[..., per] = np.minimum(d[..., per], period[per] - d[..., per])
        # (1 + 1e-9): a point on the face between two cells is in both, whatever the rounding
        out[s : s + chunk] = np.any(np.all(d <= 0.5 * dx * (1.0 + 1e-9), axis=2), axis=1)
    return out


@nb.njit(parallel=True, cache=True)
def wall_reaction(
    nf,
    first,
    x,
    v,
    vt_wall,
    rho,
    prho2,
    m,
    offsets,
    indices,
    period,
    kind,
    h,
    c0,
    alpha,
    nu,
    wall_viscous,
    out,
):
    """Force [N] on the wall rows ``first``..N-1 from their fluid neighbours (rows < nf): the
    negative of the wall terms of :func:`lagfsi.fluid.sph.rates_kernel`, pair by pair, with
    the same arithmetic (x_fw from ``separation`` at the fluid row), so that the sum over the
    interface cancels the fluid's to round-off. ``out`` (N - first, dim).

    x, v (N, dim), rho, prho2 = p/rho^2, m (N,), vt_wall (N - nf, dim) as in the fluid kernel.
    """
    n, dim = x.shape
    r2max = 4.0 * h * h
    inv_h = 1.0 / h
    sigma = kernel_sigma(kind, h, dim)
    eta2 = ETA2_ARTIFICIAL * h * h
    eta2l = ETA2_LAMINAR * h * h
    p0, p1, p2 = periods(period, dim)
    for w in nb.prange(n - first):
        j = first + w
        wv = j - nf
        rhoj = rho[j]
        mj = m[j]
        f0 = f1 = f2 = 0.0
        for k in range(offsets[j], offsets[j + 1]):
            i = indices[k]
            if i >= nf:
                break  # sorted rows: only walls follow
            xi0, xi1, xi2 = row_point(x, i, dim)
            d0, d1, d2 = separation(xi0, xi1, xi2, x, j, p0, p1, p2, dim)
            r2 = d0 * d0 + d1 * d1 + d2 * d2
            if r2 >= r2max or r2 == 0.0:
                continue
            f = kernel_grad_factor(kind, math.sqrt(r2), inv_h, sigma)  # as the fluid's kernel
            rhoi = rho[i]
            coef = -mj * (prho2[i] + prho2[j])
            lam = 0.0
            u0 = u1 = u2 = 0.0
            if wall_viscous:
                u0 = v[i, 0] - vt_wall[wv, 0]
                u1 = v[i, 1] - vt_wall[wv, 1]
                u2 = (v[i, 2] - vt_wall[wv, 2]) if dim == 3 else 0.0
                udx = u0 * d0 + u1 * d1 + u2 * d2
                if alpha > 0.0 and udx < 0.0:
                    mu = h * udx / (r2 + eta2)
                    coef -= mj * (-alpha * c0 * mu / (0.5 * (rhoi + rhoj)))
                if nu > 0.0:
                    lam = mj * nu * (rhoi + rhoj) / (rhoi * rhoj) * f * r2 / (r2 + eta2l)
            mi = m[i]
            # the fluid particle's acceleration from this pair is coef f x_fw + lam u_fw
            f0 -= mi * (coef * f * d0 + lam * u0)
            f1 -= mi * (coef * f * d1 + lam * u1)
            f2 -= mi * (coef * f * d2 + lam * u2)
        out[w, 0] = f0
        out[w, 1] = f1
        if dim == 3:
            out[w, 2] = f2


def wall_forces(model, state, nlist) -> dict[str, np.ndarray]:
    """Force [N] (per metre of depth in 2-D) the fluid exerts on each wall of ``model``, (dim,)
    by wall name, at the state's positions, velocities and densities: the reaction of the wall
    terms of the momentum equation (pressure, and with no-slip walls viscosity), summed over
    each wall's particles (:func:`wall_reaction`; its volumes p / rho^2 recomputed from the
    state). Adami walls only; ``nlist`` a neighbour list valid for the state."""
    m, st, o, f = model, state, model.options, model.fluid
    if not m.walls_in_sph:
        raise InputError("fluid.wall", o.wall, "'adami' walls for wall forces")
    nf = st.n_fluid
    volumes(st.mass, st.rho, st.p, st.work_vol, st.work_prho2)
    out = np.zeros((st.x.shape[0] - nf, m.dim))
    wall_reaction(
        nf, nf, st.x, st.v, st.vt_wall, st.rho, st.work_prho2, st.mass, nlist.offsets,
        nlist.indices, m.period, o.kernel_kind, m.h, f.c0, o.alpha if o.artificial else 0.0,
        f.nu if o.laminar else 0.0, o.wall_viscosity == "no_slip", out,
    )  # fmt: skip
    return {name: out[m.wall_of == k].sum(axis=0) for k, name in enumerate(m.wall_names)}
