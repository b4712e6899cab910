"""Open boundaries: inflow and outflow buffer zones that create and delete fluid particles.

An open boundary is an axis-aligned box, a *buffer* a few particle layers deep, beside a plane
through which the flow enters or leaves the domain (Tafuni, Dominguez, Vacondio & Crespo
2018, Comput. Methods Appl. Mech. Engrg. 342:604, "A versatile algorithm for the treatment of
open boundary conditions in SPH"). Its particles are fluid rows that the SPH sums see like any
other (so the domain's particles near the plane have a full kernel support), but whose own
values are imposed, not integrated:

- **inflow**: the velocity is prescribed, ``velocity(points (n, dim), t) -> (n, dim)`` [m/s];
  the pressure is extrapolated from the domain (first order, from the mirror point across the
  plane: a zero normal gradient would tilt the pressure gradient a channel needs); the density
  follows from the inverse EOS.
- **outflow**: the pressure is prescribed (``pressure`` [Pa] gauge, the density from the
  inverse EOS); the velocity along the axis is the domain's at the mirror point (zero normal
  gradient), the transverse components zero (a buffer particle feels no wall, and a vortex
  leaving would otherwise carry it into one).
- **non-reflecting outflow** (``non_reflecting``): a prescribed pressure reflects sound (a
  wave returns inverted), so a channel between a velocity inlet and such an outlet is a
  quarter-wave resonator, f = c0 / (4 L), which a weakly compressible fluid's low c0 puts
  near the time scales of the flow and of a structure in it. A non-reflecting outflow's
  pressure is instead that of a plane wave leaving (p' = rho0 c0 u', the 1-D characteristic
  condition; Poinsot & Lele 1992, J. Comput. Phys. 101:104):

      p_b = p_out + rho0 c0 (u_n - U_in),

  u_n the buffer's mean outward velocity (of its fitted values), U_in the volume the inflows
  bring in per second per unit of outflow area (their prescribed normal velocities' means
  times their areas, over the outflows' total area). A nearly incompressible flow, however
  it speeds up, leaves at U_in and so at p_out; only sound changes the pressure, and leaves.

Particles change zone by their position, every step: a buffer particle that crosses the
inflow plane joins the domain and owes a new buffer particle a buffer length L upstream (at
the same transverse position, so a buffer filled on the lattice stays one); a domain particle
that crosses the outflow plane joins its buffer and is deleted once it is L past the plane.
The rows change only when the neighbour list is rebuilt (:func:`renew`): a buffer is at least
2h + skin/2 deep, so that no domain particle ever misses a particle owed or sees one kept too
long. The mass that crosses each plane is counted (``state.open_mass``, net into the domain
[kg]), so the domain's mass balance is exact. SI units.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numba as nb
import numpy as np

from ..core import Box, kernel_w
from ..errors import InputError

Array = np.ndarray

#: ``state.zone`` of a row that left the domain for good (deleted at the next rebuild).
LEAVING = -1
#: A mirror point's least-squares fit is used only while its matrix' pivots stay above this
#: fraction of the largest (else the Shepard average, order 0).
MIN_PIVOT = 1e-6

AXES = "xyz"


@dataclass(frozen=True)
class OpenBoundary:
    """An inflow or outflow buffer (module docstring).

    ``box``: the buffer, whose length along ``axis`` is L = ``layers`` dx; ``sign`` +1 or -1:
    the direction of the flow through the plane along ``axis`` (into the domain at an inflow,
    out of it at an outflow). The plane is the box's downstream face for an inflow, its
    upstream face for an outflow. ``velocity`` (inflow) [m/s], ``pressure`` (outflow) [Pa],
    ``non_reflecting`` (outflow): the plane-wave condition instead of the pressure alone.
    """

    name: str
    inflow: bool
    box: Box
    axis: int
    sign: int
    layers: int
    velocity: Callable[[Array, float], Array] | None = None
    pressure: float = 0.0
    non_reflecting: bool = False

    @property
    def area(self) -> float:
        """The buffer's cross-section [m^2; m in 2-D]: its extent across ``axis``."""
        extent = np.asarray(self.box.upper) - np.asarray(self.box.lower)
        return float(np.prod(np.delete(extent, self.axis)))

    @property
    def plane(self) -> float:
        """The plane's coordinate along ``axis`` [m]."""
        lo, hi = self.box.lower[self.axis], self.box.upper[self.axis]
        return (hi if self.sign > 0 else lo) if self.inflow else (lo if self.sign > 0 else hi)

    def describe(self) -> str:
        side = f"{'+' if self.sign > 0 else '-'}{AXES[self.axis]}"
        what = "inflow" if self.inflow else f"outflow at {self.pressure:g} Pa"
        if self.non_reflecting:
            what = "non-reflecting " + what
        return f"{what} {self.name!r} ({side} through {AXES[self.axis]} = {self.plane:g} m, {self.layers} layers)"

    def prescribed_velocity(self, points: Array, t: float) -> Array:
        """The inflow velocity (n, dim) [m/s] at ``points`` (n, dim) and time ``t`` [s]."""
        v = np.asarray(self.velocity(points, t), float)
        if v.shape != points.shape or not np.all(np.isfinite(v)):
            raise InputError(f"inflow[{self.name}].velocity", "callable",
                             f"finite velocities of shape {points.shape} in m/s at t = {t:g} s")  # fmt: skip
        return v


def min_layers(h_dx: float, skin: float) -> int:
    """The fewest lattice layers a buffer may have at smoothing length ``h_dx`` dx and Verlet
    skin ``skin`` h (FluidOptions): 2h + skin h / 2, the kernel support and the most a
    particle moves between rebuilds (module docstring)."""
    return math.ceil(2.0 * h_dx + 0.5 * skin * h_dx - 1e-9)


def parse_direction(field: str, direction: str, dim: int) -> tuple[int, int]:
    """(axis, sign) of a direction such as "+x" or "-y"."""
    d = str(direction).strip().lower()
    if len(d) != 2 or d[0] not in "+-" or d[1] not in AXES[:dim]:
        raise InputError(field, direction, f"'+x', '-x', ... (an axis of {AXES[:dim]} with a sign)")
    return AXES.index(d[1]), (1 if d[0] == "+" else -1)


def make_boundary(name: str, inflow: bool, lower, upper, direction: str, dx: float,
                  min_depth: float, velocity=None, pressure: float = 0.0,
                  non_reflecting: bool = False) -> OpenBoundary:  # fmt: skip
    """An :class:`OpenBoundary` with its inputs checked: the box [lower, upper] [m] a whole
    number of layers of ``dx`` [m] deep along ``direction`` and at least ``min_depth`` [m]."""
    what = "inflow" if inflow else "outflow"
    lo, hi = np.asarray(lower, float), np.asarray(upper, float)
    box = Box(tuple(lo), tuple(hi))
    axis, sign = parse_direction(f"{what}[{name}].direction", direction, lo.size)
    depth = hi[axis] - lo[axis]
    layers = int(round(depth / dx))
    if abs(depth - layers * dx) > 1e-6 * dx or depth < min_depth - 1e-9 * dx:
        raise InputError(
            f"{what}[{name}].upper", upper,
            f"a buffer a whole number of layers of dx = {dx:g} m deep along "
            f"{AXES[axis]}, at least {math.ceil(min_depth / dx - 1e-9)} layers "
            f"({min_depth:.4g} m: the kernel support 2h and half the skin); it is {depth:.6g} m",
        )  # fmt: skip
    if inflow and not callable(velocity):
        raise InputError(f"inflow[{name}].velocity", velocity, "a function velocity(points, t)")
    if not np.isfinite(pressure):
        raise InputError(f"outflow[{name}].pressure", pressure, "a finite pressure in Pa")
    if non_reflecting and inflow:
        raise InputError(f"inflow[{name}].non_reflecting", non_reflecting, "false (outflows only)")
    return OpenBoundary(name, inflow, box, axis, sign, layers, velocity, float(pressure),
                        bool(non_reflecting))  # fmt: skip


class Zones:
    """The open boundaries of a model as the kernels take them: per boundary its axis, sign,
    plane [m], depth L [m], inflow flag and the box's transverse bounds (nb, dim) [m]; and the
    outflows' total cross-section [m^2; m in 2-D]."""

    def __init__(self, boundaries: list[OpenBoundary], dx: float) -> None:
        self.boundaries = boundaries
        nbd = len(boundaries)
        self.axis = np.array([b.axis for b in boundaries], np.int64)
        self.sign = np.array([b.sign for b in boundaries], np.float64)
        self.plane = np.array([b.plane for b in boundaries], np.float64)
        self.depth = np.array([b.layers * dx for b in boundaries], np.float64)
        self.inflow = np.array([b.inflow for b in boundaries], np.bool_)
        dim = len(boundaries[0].box.lower) if nbd else 1
        self.lower = np.array([b.box.lower for b in boundaries], np.float64).reshape(nbd, dim)
        self.upper = np.array([b.box.upper for b in boundaries], np.float64).reshape(nbd, dim)
        self.outflow_area = sum(b.area for b in boundaries if not b.inflow)


# ---------------------------------------------------------------------------------------------
# Every step: zones by position, the mass that crossed, the buffers' imposed values


@nb.njit(parallel=True, cache=True)
def _classify(nf, x, zone, spawn, axis, sign, plane, depth, inflow, lower, upper, crossed):
    """New ``zone`` of each fluid row from its position (module docstring); ``crossed[i]`` =
    k + 1 if row i entered the domain through boundary k, -(k + 1) if it left through it, else
    0; ``spawn[i]`` = k + 1 when an inflow buffer particle of boundary k entered (one owed)."""
    nbd = axis.shape[0]
    dim = x.shape[1]
    for i in nb.prange(nf):
        crossed[i] = 0
        z = zone[i]
        if z < 0:
            continue
        if z > 0:
            k = z - 1
            s = sign[k] * (x[i, axis[k]] - plane[k])
            if inflow[k]:
                if s >= 0.0:
                    zone[i] = 0
                    spawn[i] = k + 1
                    crossed[i] = k + 1
                elif s < -depth[k]:  # carried back out by a reversed inflow
                    zone[i] = LEAVING
            elif s < 0.0:
                zone[i] = 0
                crossed[i] = k + 1
            elif s >= depth[k]:
                zone[i] = LEAVING
            continue
        for k in range(nbd):
            s = sign[k] * (x[i, axis[k]] - plane[k])
            inside = (s < 0.0) if inflow[k] else (s >= 0.0)
            if not inside or s < -2.0 * depth[k] or s > 2.0 * depth[k]:
                continue
            for d in range(dim):
                if d != axis[k] and not (lower[k, d] <= x[i, d] <= upper[k, d]):
                    inside = False
            if inside:
                # a backflow through an inflow plane leaves the domain for good; an outflow
                # takes the particle into its buffer
                zone[i] = LEAVING if inflow[k] else k + 1
                crossed[i] = -(k + 1)
                break


@nb.njit(parallel=True, cache=True)
def kernel_fit(xb, xm, xs, vals, vols, h, kind, order, out):
    """Values at the points ``xb`` (nb, dim) [m] from a kernel-weighted least-squares fit about
    the points ``xm`` (nb, dim) (an open boundary's mirror points; or xb itself for a probe)
    to the sources ``xs`` (ns, dim) with ``vals`` (ns, nq) and volumes ``vols`` (ns,) [m^dim]:
    order 1 f(xb) = c + g . (xb - xm) (Tafuni et al. 2018; the step g . (xb - xm) limited to
    the spread max f_j - min f_j of the sources, so that noise is not amplified), order 0 the
    Shepard average sum_j f_j W_j V_j / sum_j W_j V_j at xm; ``out`` (nb, nq); a point with no source within
    2h keeps ``out``'s value. Brute force over the sources: for the few points near a plane
    or a probe."""
    dim = xb.shape[1]
    nq = vals.shape[1]
    m = dim + 1
    r2max = 4.0 * h * h
    for b in nb.prange(xb.shape[0]):
        A = np.zeros((m, m))
        c = np.zeros((m, nq))
        lo = np.full(nq, np.inf)
        hi = np.full(nq, -np.inf)
        for j in range(xs.shape[0]):
            r = np.empty(m)
            r[0] = 1.0
            r2 = 0.0
            for d in range(dim):
                r[d + 1] = xs[j, d] - xm[b, d]
                r2 += r[d + 1] * r[d + 1]
            if r2 >= r2max:
                continue
            w = kernel_w(kind, math.sqrt(r2), h, dim) * vols[j]
            for p in range(m):
                for q in range(m):
                    A[p, q] += w * r[p] * r[q]
                for q in range(nq):
                    c[p, q] += w * r[p] * vals[j, q]
            for q in range(nq):
                lo[q] = min(lo[q], vals[j, q])
                hi[q] = max(hi[q], vals[j, q])
        if A[0, 0] <= 0.0:
            continue
        ok = order == 1
        if ok:  # Gaussian elimination with partial pivoting on the (dim + 1) system
            M = A.copy()
            rhs = c.copy()
            big = 0.0
            for p in range(m):
                big = max(big, abs(M[p, p]))
            for p in range(m):
                piv = p
                for q in range(p + 1, m):
                    if abs(M[q, p]) > abs(M[piv, p]):
                        piv = q
                if abs(M[piv, p]) <= MIN_PIVOT * big:
                    ok = False
                    break
                if piv != p:
                    for q in range(m):
                        M[p, q], M[piv, q] = M[piv, q], M[p, q]
                    for q in range(nq):
                        rhs[p, q], rhs[piv, q] = rhs[piv, q], rhs[p, q]
                for q in range(p + 1, m):
                    f = M[q, p] / M[p, p]
                    for s in range(p, m):
                        M[q, s] -= f * M[p, s]
                    for s in range(nq):
                        rhs[q, s] -= f * rhs[p, s]
            if ok:
                for p in range(m - 1, -1, -1):
                    for s in range(nq):
                        acc = rhs[p, s]
                        for q in range(p + 1, m):
                            acc -= M[p, q] * rhs[q, s]
                        rhs[p, s] = acc / M[p, p]
                for q in range(nq):
                    ext = 0.0
                    for d in range(dim):
                        ext += rhs[d + 1, q] * (xb[b, d] - xm[b, d])
                    # the gradient's step limited to the sources' spread: a noisy gradient
                    # carried several spacings out would amplify the noise
                    spread = hi[q] - lo[q]
                    out[b, q] = rhs[0, q] + min(max(ext, -spread), spread)
        if not ok:
            for q in range(nq):
                out[b, q] = c[0, q] / A[0, 0]


def classify(model, state) -> None:
    """Zones by position after a drift, and the mass that crossed each plane into
    ``state.open_mass`` (nb,) [kg] (module docstring)."""
    zn = model.zones
    nf = state.n_fluid
    crossed = np.empty(nf, np.int8)
    _classify(nf, state.x, state.zone, state.spawn, zn.axis, zn.sign, zn.plane, zn.depth,
              zn.inflow, zn.lower, zn.upper, crossed)  # fmt: skip
    rows = np.flatnonzero(crossed)
    if rows.size:
        c = crossed[rows].astype(np.int64)
        state.open_mass += np.bincount(np.abs(c) - 1, weights=np.sign(c) * state.mass[rows],
                                       minlength=len(zn.boundaries))  # fmt: skip


def impose(model, state) -> None:
    """The buffers' values at the state's time: inflow velocity prescribed and pressure
    extrapolated from the domain, outflow pressure prescribed and velocity extrapolated; the
    densities by the inverse EOS (module docstring). Rows leaving keep their values."""
    zn, f = model.zones, model.fluid
    nf = state.n_fluid
    zone = state.zone
    x = state.x[:nf]
    domain = zone == 0
    # The inflows first: a non-reflecting outflow's reference U_in is the volume they bring in
    # per second, q, over the outflows' total area (module docstring).
    order = sorted(range(len(zn.boundaries)), key=lambda k: not zn.boundaries[k].inflow)
    q = 0.0  # [m^3/s; m^2/s in 2-D]
    for k in order:
        bd = zn.boundaries[k]
        rows = np.flatnonzero(zone == k + 1)
        if rows.size == 0:
            continue
        a, L = bd.axis, zn.depth[k]
        xb = x[rows]
        xm = xb.copy()
        xm[:, a] = 2.0 * zn.plane[k] - xb[:, a]  # the mirror points across the plane
        s = zn.sign[k] * (x[:, a] - zn.plane[k]) * (1.0 if bd.inflow else -1.0)
        near = domain & (s >= -model.h) & (s <= L + 2.0 * model.h)
        for d in range(model.dim):
            if d != a:
                near &= x[:, d] >= zn.lower[k, d] - 2.0 * model.h
                near &= x[:, d] <= zn.upper[k, d] + 2.0 * model.h
        src = np.flatnonzero(near)
        vols = state.mass[src] / state.rho[src]
        if bd.inflow:
            out = state.p[rows][:, None].copy()
            kernel_fit(xb, xm, x[src], state.p[src][:, None].copy(), vols, model.h,
                       model.options.kernel_kind, 1, out)  # fmt: skip
            state.v[rows] = bd.prescribed_velocity(xb, state.t)
            state.rho[rows] = f.density(out[:, 0])
            q += zn.sign[k] * state.v[rows, a].mean() * bd.area
        else:
            out = state.v[rows].copy()
            kernel_fit(xb, xm, x[src], np.ascontiguousarray(state.v[src]), vols, model.h,
                       model.options.kernel_kind, 0, out)  # fmt: skip
            # along the axis only: a buffer particle feels no wall, and a transverse velocity
            # (a vortex leaving) would carry it into one
            state.v[rows] = 0.0
            state.v[rows, a] = out[:, a]
            p_out = bd.pressure
            if bd.non_reflecting:
                u_in = q / zn.outflow_area
                p_out += f.rho0 * f.c0 * (zn.sign[k] * out[:, a].mean() - u_in)
            state.rho[rows] = f.density(p_out + f.p_background)
    held = np.flatnonzero(zone)
    state.p[held] = f.pressure(state.rho[held])


def hold(state) -> None:
    """Zero the rates of the buffer and leaving rows: their values are imposed, not
    integrated (the half-steps then keep what :func:`impose` set)."""
    held = np.flatnonzero(state.zone)
    state.a[held] = 0.0
    state.drho[held] = 0.0


# ---------------------------------------------------------------------------------------------
# At a neighbour-list rebuild: the rows change


def renew(model, state) -> None:
    """Delete the rows that left (zone LEAVING) and add the buffer particles owed (one a
    buffer length upstream of each row with ``spawn`` set), at the state's time; the new rows
    come after the kept fluid rows, before the walls."""
    zn = model.zones
    nf = state.n_fluid
    owed = np.flatnonzero(state.spawn[:nf])
    gone = state.zone == LEAVING
    if owed.size == 0 and not gone.any():
        return
    k = state.spawn[owed].astype(np.int64) - 1
    xn = state.x[owed].copy()
    xn[np.arange(owed.size), zn.axis[k]] -= zn.sign[k] * zn.depth[k]
    state.spawn[owed] = 0
    vn = np.zeros_like(xn)
    for b in np.unique(k):
        sel = k == b
        vn[sel] = zn.boundaries[b].prescribed_velocity(xn[sel], state.t)
    new = {
        "x": xn, "v": vn, "rho": state.rho[owed], "mass": np.full(owed.size, model.particle_mass),
        "zone": (k + 1).astype(np.int8),
    }  # fmt: skip
    state.resize_fluid(np.flatnonzero(~gone), new)
