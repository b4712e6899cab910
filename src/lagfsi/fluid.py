"""Weakly-compressible SPH (WCSPH) water: the fluid, its equation of state and the rate kernels.

For a fluid particle i with neighbours j (fluid and, for Adami walls, wall particles), with
x_ij = x_i - x_j, r = |x_ij|, grad_i W_ij = (dW/dr) x_ij / r, V_j = m_j / rho_j (seed §2,
eqs. 3-8; Monaghan 2005, Rep. Prog. Phys. 68:1703):

continuity   d rho_i/dt = rho_i sum_j V_j (v_i - v_j) . grad_i W_ij  +  D_i
delta-SPH    D_i = delta h c0 sum_j psi_ij (x_j - x_i) . grad_i W_ij / r^2 V_j   (fluid j only)
             Molteni & Colagrossi 2009 (Comput. Phys. Commun. 180:861): psi_ij = 2 (rho_j - rho_i);
             Antuono et al. 2010 (Comput. Phys. Commun. 181:532): psi_ij = 2 (rho_j - rho_i)
             - (<grad rho>_i + <grad rho>_j) . (x_j - x_i), with the renormalised gradient
             <grad rho>_i = L_i sum_j (rho_j - rho_i) grad_i W_ij V_j,
             L_i = [sum_j grad_i W_ij (x) (x_j - x_i) V_j]^-1. The Antuono form vanishes for a
             linear density field (the hydrostatic one) even where the kernel is cut by a free
             surface; the Molteni form does not.
momentum     dv_i/dt = - sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2) grad_i W_ij      (pressure)
                       - sum_j m_j Pi_ij grad_i W_ij                               (artificial)
                       + sum_j m_j nu (rho_i + rho_j)/(rho_i rho_j)
                               x_ij . grad_i W_ij / (r^2 + eta^2) (v_i - v_j)      (laminar)
                       + g
             Pi_ij = -alpha c0 mu_ij / rho_bar_ij if v_ij . x_ij < 0 (else 0),
             mu_ij = h v_ij . x_ij / (r^2 + 0.01 h^2)  (Monaghan 1992, ARA&A 30:543);
             laminar term: Morris, Fox & Zhu 1997 (J. Comput. Phys. 136:214), mu = rho nu, with
             eta^2 = 0.001 h^2 (Morris's 0.01 h^2 makes the operator's lattice sum for a
             quadratic profile 1.5 % low with Wendland C2 at h = 1.5 dx; 0.001 h^2: 0.4 %).
             The paper's eq. 8 writes p/rho where the momentum-conserving form has p/rho^2.
density sum  rho_i = sum_j m_j W_ij (j = i included), the option to the continuity equation.
EOS          linear  p = K (rho/rho0 - 1) + p_b        (K = rho0 c0^2)
             Tait    p = (K/gamma) ((rho/rho0)^gamma - 1) + p_b   (Batchelor 1967; Monaghan 1994)

All kernels are gather loops over CSR rows whose entries are sorted ascending, so that fluid
neighbours (indices < n_fluid) come before wall ones; each particle writes only its own slot.
SI units: positions m, velocities m/s, densities kg/m^3, pressures Pa, masses kg (per metre of
depth in 2-D).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numba as nb
import numpy as np

from .errors import InputError, as_number, check_positive
from .kernels import KERNELS, kernel_dwdr, kernel_w

Array = np.ndarray

EOS_KINDS = {"linear": 0, "tait": 1}
DENSITY_KINDS = ("continuity", "summation")
DIFFUSION_KINDS = {"antuono": 0, "molteni": 1}
WALL_KINDS = ("adami", "lennard_jones")
WALL_VISCOSITY = ("no_slip", "free_slip")
VISCOSITY_KINDS = ("artificial", "laminar", "both")
ANTUONO = 0
#: Regularisation of 1/r^2 in the artificial (Monaghan: 0.01) and laminar viscosity, times h^2.
ETA2_ARTIFICIAL = 0.01
ETA2_LAMINAR = 0.001
#: |det L^-1| below which the renormalised density gradient is set to zero (too few neighbours).
MIN_RENORMALISATION_DET = 1e-2


@dataclass(frozen=True)
class Fluid:
    """A weakly-compressible liquid.

    Attributes:
        rho0: reference density [kg/m^3].
        K: bulk modulus at rho0 [Pa]; give K or ``c0`` (K = rho0 c0^2), not both.
        c0: sound speed at rho0 [m/s]; an artificial value (>= 10 x the fastest flow speed) keeps
            the time step large while the density varies by ~1 % (Monaghan 1994).
        nu: kinematic viscosity [m^2/s] for the laminar (Morris) term; water 1e-6.
        eos: "linear" (default) or "tait".
        gamma: Tait exponent (7 for water).
        p_background: background pressure p_b [Pa], the EOS pressure at rho0.
    """

    rho0: float = 1000.0
    K: float | None = None
    c0: float | None = None
    nu: float = 0.0
    eos: str = "linear"
    gamma: float = 7.0
    p_background: float = 0.0
    name: str = "fluid"

    def __post_init__(self) -> None:
        f = f"fluid[{self.name}]"
        object.__setattr__(self, "rho0", check_positive(f"{f}.rho0", self.rho0))
        if (self.K is None) == (self.c0 is None):
            raise InputError(f"{f}.K/c0", (self.K, self.c0), "exactly one of K [Pa] or c0 [m/s]")
        if self.K is not None:
            object.__setattr__(self, "K", check_positive(f"{f}.K", self.K))
            object.__setattr__(self, "c0", math.sqrt(self.K / self.rho0))
        else:
            c0 = check_positive(f"{f}.c0", self.c0)
            object.__setattr__(self, "c0", c0)
            object.__setattr__(self, "K", self.rho0 * c0 * c0)
        nu = as_number(f"{f}.nu", self.nu, "a finite number >= 0 (m^2/s)")
        if not (math.isfinite(nu) and nu >= 0.0):
            raise InputError(f"{f}.nu", self.nu, "a finite number >= 0 (m^2/s)")
        object.__setattr__(self, "nu", nu)
        if self.eos not in EOS_KINDS:
            raise InputError(f"{f}.eos", self.eos, f"one of {list(EOS_KINDS)}")
        object.__setattr__(self, "gamma", check_positive(f"{f}.gamma", self.gamma))
        pb = as_number(f"{f}.p_background", self.p_background, "a finite pressure [Pa]")
        if not math.isfinite(pb):
            raise InputError(f"{f}.p_background", pb, "a finite pressure [Pa]")
        object.__setattr__(self, "p_background", pb)

    def with_sound_speed(self, c0: float) -> Fluid:
        """The same liquid with an artificial sound speed ``c0`` [m/s] (K = rho0 c0^2)."""
        return replace(self, K=None, c0=c0)

    @property
    def eos_params(self) -> tuple[float, float, float, float, int]:
        """(rho0, K, gamma, p_b, eos kind) as the kernels take them."""
        return self.rho0, self.K, self.gamma, self.p_background, EOS_KINDS[self.eos]

    def pressure(self, rho: Array) -> Array:
        """EOS pressure [Pa] of density ``rho`` [kg/m^3] (array or scalar)."""
        r = np.asarray(rho, float) / self.rho0
        if self.eos == "tait":
            return self.K / self.gamma * (r**self.gamma - 1.0) + self.p_background
        return self.K * (r - 1.0) + self.p_background

    def density(self, p: Array) -> Array:
        """Inverse EOS: density [kg/m^3] at pressure ``p`` [Pa]."""
        dp = np.asarray(p, float) - self.p_background
        if self.eos == "tait":
            return self.rho0 * (1.0 + self.gamma * dp / self.K) ** (1.0 / self.gamma)
        return self.rho0 * (1.0 + dp / self.K)

    def sound_speed(self, rho: float) -> float:
        """Local sound speed sqrt(dp/drho) [m/s] at density ``rho``."""
        if self.eos == "tait":
            return self.c0 * (rho / self.rho0) ** (0.5 * (self.gamma - 1.0))
        return self.c0


#: Water with its real bulk modulus (validation.md): rho0 = 1000 kg/m^3, K = 2.15 GPa
#: (c0 = 1466 m/s), nu = 1e-6 m^2/s.
WATER = Fluid(rho0=1000.0, K=2.15e9, nu=1e-6, name="water")


@dataclass(frozen=True)
class FluidOptions:
    """Choices of the WCSPH method (see the module docstring for the equations).

    kernel: "wendland_c2" (default) or "cubic_spline" (the paper's eq. 4).
    h_dx: smoothing length h / dx (support 2h). The default 1.5 keeps the Wendland C2 gradient
        consistent on the particle lattice: its moment sum_j V_j x_ji (x) grad_i W_ij, which a
        hydrostatic column needs to be the identity, is 1 - 2.6e-3 at h = 1.5 dx but 1 - 2.6e-2
        at 1.3 dx (a 2.6 % pressure error); the cubic spline gives 1 + 1.0e-2 at 1.3 dx.
    density: "continuity" (default) or "summation".
    delta: delta-SPH coefficient (0 switches the density diffusion off); diffusion "antuono"
        (default) or "molteni".
    viscosity: "artificial" (Monaghan, coefficient ``alpha``), "laminar" (Morris, the fluid's
        nu) or "both".
    wall: "adami" (pressure extrapolated to wall particles, Adami, Hu & Adams 2012) or
        "lennard_jones" (the paper's eq. 7, exponents 12 and 4; walls are not SPH particles).
    wall_viscosity: "free_slip" (no viscous term with walls) or "no_slip" (Adami's extrapolated
        wall velocity 2 v_w - v_hat in the viscous terms). Adami walls only.
    lj_strength: D of eq. 7 [m^2/s^2] (default c0^2); lj_r0: its range r0 / dx (default 1).
    clamp_pressure: evaluate the EOS at max(rho, rho0), so that no pressure falls below the
        background (Hughes & Graham 2010, J. Hydraul. Res. 48:61): density summation needs it at
        free surfaces, where the cut kernel under-counts rho and the negative pressure would
        pull fluid into the walls. Off by default.
    cfl: acoustic time-step factor, dt <= cfl h / (c + |v|max); viscous 0.125 h^2/nu and
        force 0.25 sqrt(h/|a|max) (validation.md §9).
    skin: Verlet-list skin / h; the list is rebuilt when a particle has moved skin/2.
    """

    kernel: str = "wendland_c2"
    h_dx: float = 1.5
    density: str = "continuity"
    delta: float = 0.1
    diffusion: str = "antuono"
    viscosity: str = "artificial"
    alpha: float = 0.02
    wall: str = "adami"
    wall_viscosity: str = "free_slip"
    lj_strength: float | None = None
    lj_r0: float = 1.0
    clamp_pressure: bool = False
    cfl: float = 0.25
    skin: float = 0.25

    def __post_init__(self) -> None:
        choices = (
            ("kernel", self.kernel, list(KERNELS)),
            ("density", self.density, list(DENSITY_KINDS)),
            ("diffusion", self.diffusion, list(DIFFUSION_KINDS)),
            ("viscosity", self.viscosity, list(VISCOSITY_KINDS)),
            ("wall", self.wall, list(WALL_KINDS)),
            ("wall_viscosity", self.wall_viscosity, list(WALL_VISCOSITY)),
        )
        for name, value, allowed in choices:
            if value not in allowed:
                raise InputError(f"fluid_options.{name}", value, f"one of {allowed}")
        h_dx = check_positive("fluid_options.h_dx", self.h_dx)
        if not 0.9 <= h_dx <= 2.5:
            raise InputError("fluid_options.h_dx", self.h_dx, "h/dx in [0.9, 2.5]")
        for name in ("delta", "alpha"):
            val = as_number(f"fluid_options.{name}", getattr(self, name), "a finite number >= 0")
            if not (math.isfinite(val) and val >= 0):
                raise InputError(f"fluid_options.{name}", val, "a finite number >= 0")
        if self.lj_strength is not None:
            check_positive("fluid_options.lj_strength", self.lj_strength)
        check_positive("fluid_options.lj_r0", self.lj_r0)
        cfl = check_positive("fluid_options.cfl", self.cfl)
        if cfl > 0.5:
            raise InputError("fluid_options.cfl", cfl, "an acoustic Courant number in (0, 0.5]")
        skin = as_number("fluid_options.skin", self.skin, "a number in [0, 1] (times h)")
        if not 0.0 <= skin <= 1.0:
            raise InputError("fluid_options.skin", skin, "a number in [0, 1] (times h)")

    @property
    def kernel_kind(self) -> int:
        return KERNELS[self.kernel]

    @property
    def laminar(self) -> bool:
        return self.viscosity in ("laminar", "both")

    @property
    def artificial(self) -> bool:
        return self.viscosity in ("artificial", "both")


# ---------------------------------------------------------------------------------------------
# Equation of state (scalar, for the kernels)


@nb.njit(cache=True, inline="always")
def eos_pressure(rho: float, rho0: float, K: float, gamma: float, p_b: float, kind: int) -> float:
    """Linear (kind 0) or Tait (kind 1) EOS pressure [Pa]."""
    if kind == 1:
        return K / gamma * ((rho / rho0) ** gamma - 1.0) + p_b
    return K * (rho / rho0 - 1.0) + p_b


@nb.njit(cache=True, inline="always")
def eos_density(p: float, rho0: float, K: float, gamma: float, p_b: float, kind: int) -> float:
    """Inverse of :func:`eos_pressure` [kg/m^3]."""
    if kind == 1:
        base = 1.0 + gamma * (p - p_b) / K
        return rho0 * base ** (1.0 / gamma) if base > 0.0 else 0.0
    return rho0 * (1.0 + (p - p_b) / K)


@nb.njit(cache=True)
def eos_fill(rho, p, n, rho0, K, gamma, p_b, kind, clamp):
    """p[i] = EOS(rho[i]) for the first ``n`` particles (serial: memory-bound); with ``clamp``
    no pressure below p_b (the EOS at max(rho, rho0), Hughes & Graham 2010)."""
    for i in range(n):
        p[i] = eos_pressure(max(rho[i], rho0) if clamp else rho[i], rho0, K, gamma, p_b, kind)


@nb.njit(cache=True)
def volumes(m, rho, p, vol, prho2):
    """vol = m / rho [m^3] and prho2 = p / rho^2 [Pa m^6/kg^2] of every particle, once per
    evaluation, so that the pair loops divide less."""
    for i in range(m.shape[0]):
        vol[i] = m[i] / rho[i]
        prho2[i] = p[i] / (rho[i] * rho[i])


# ---------------------------------------------------------------------------------------------
# Pair geometry


@nb.njit(cache=True, inline="always")
def separation(xi0, xi1, xi2, x, j, p0, p1, p2, dim):
    """x_i - x_j [m] as three scalars (the third 0 in 2-D), to the nearest periodic image.

    x_i and the periods (p0, p1, p2; 0 = not periodic) come in as scalars that the caller loads
    once per row: loads from arrays inside the pair loop are not hoisted (they may alias the
    output arrays), and they cost about a third of a light pair loop.
    """
    d0 = xi0 - x[j, 0]
    if p0 > 0.0:
        d0 -= p0 * np.rint(d0 / p0)
    d1 = xi1 - x[j, 1]
    if p1 > 0.0:
        d1 -= p1 * np.rint(d1 / p1)
    d2 = 0.0
    if dim == 3:
        d2 = xi2 - x[j, 2]
        if p2 > 0.0:
            d2 -= p2 * np.rint(d2 / p2)
    return d0, d1, d2


@nb.njit(cache=True, inline="always")
def row_point(x, i, dim):
    """x_i as three scalars (the third 0 in 2-D)."""
    return x[i, 0], x[i, 1], (x[i, 2] if dim == 3 else 0.0)


@nb.njit(cache=True, inline="always")
def periods(period, dim):
    """The periods as three scalars (0 = not periodic)."""
    return period[0], period[1], (period[2] if dim == 3 else 0.0)


# ---------------------------------------------------------------------------------------------
# Rate kernels


@nb.njit(parallel=True, cache=True)
def density_summation(nf, x, m, offsets, indices, period, kind, h, with_walls, rho_out):
    """rho_i = m_i W(0) + sum_j m_j W_ij [kg/m^3] for the ``nf`` fluid particles.

    Wall neighbours count when ``with_walls`` (Adami walls are SPH particles; LJ walls are not).
    """
    dim = x.shape[1]
    r2max = 4.0 * h * h
    w0 = kernel_w(kind, 0.0, h, dim)
    p0, p1, p2 = periods(period, dim)
    for i in nb.prange(nf):
        xi0, xi1, xi2 = row_point(x, i, dim)
        s = m[i] * w0
        for k in range(offsets[i], offsets[i + 1]):
            j = indices[k]
            if j >= nf and not with_walls:
                break
            d0, d1, d2 = separation(xi0, xi1, xi2, x, j, p0, p1, p2, dim)
            r2 = d0 * d0 + d1 * d1 + d2 * d2
            if r2 < r2max:
                s += m[j] * kernel_w(kind, math.sqrt(r2), h, dim)
        rho_out[i] = s


@nb.njit(parallel=True, cache=True)
def density_gradient(nf, x, rho, vol, offsets, indices, period, kind, h, out):
    """Renormalised density gradient <grad rho>_i [kg/m^4] (Antuono et al. 2010), fluid j only.

    Set to zero where the renormalisation matrix is near-singular (a particle with too few
    neighbours, e.g. a splash), which turns the Antuono correction into the Molteni form there.
    """
    dim = x.shape[1]
    r2max = 4.0 * h * h
    p0, p1, p2 = periods(period, dim)
    for i in nb.prange(nf):
        xi0, xi1, xi2 = row_point(x, i, dim)
        m00 = m01 = m02 = m11 = m12 = m22 = 0.0
        g0 = g1 = g2 = 0.0
        rhoi = rho[i]
        for k in range(offsets[i], offsets[i + 1]):
            j = indices[k]
            if j >= nf:
                break
            d0, d1, d2 = separation(xi0, xi1, xi2, x, j, p0, p1, p2, dim)
            r2 = d0 * d0 + d1 * d1 + d2 * d2
            if r2 >= r2max or r2 == 0.0:
                continue
            r = math.sqrt(r2)
            vf = vol[j] * kernel_dwdr(kind, r, h, dim) / r  # V_j (dW/dr)/r
            # L^-1 = sum_j grad W (x) (x_j - x_i) V_j = -sum_j V_j f x_ij (x) x_ij (symmetric)
            m00 -= vf * d0 * d0
            m01 -= vf * d0 * d1
            m11 -= vf * d1 * d1
            m02 -= vf * d0 * d2
            m12 -= vf * d1 * d2
            m22 -= vf * d2 * d2
            drj = (rho[j] - rhoi) * vf
            g0 += drj * d0
            g1 += drj * d1
            g2 += drj * d2
        if dim == 2:
            det = m00 * m11 - m01 * m01
            if abs(det) < MIN_RENORMALISATION_DET:
                out[i, 0] = 0.0
                out[i, 1] = 0.0
                continue
            out[i, 0] = (m11 * g0 - m01 * g1) / det
            out[i, 1] = (m00 * g1 - m01 * g0) / det
        else:
            c00 = m11 * m22 - m12 * m12
            c01 = m02 * m12 - m01 * m22
            c02 = m01 * m12 - m02 * m11
            det = m00 * c00 + m01 * c01 + m02 * c02
            if abs(det) < MIN_RENORMALISATION_DET:
                out[i, 0] = 0.0
                out[i, 1] = 0.0
                out[i, 2] = 0.0
                continue
            c11 = m00 * m22 - m02 * m02
            c12 = m01 * m02 - m00 * m12
            c22 = m00 * m11 - m01 * m01
            out[i, 0] = (c00 * g0 + c01 * g1 + c02 * g2) / det
            out[i, 1] = (c01 * g0 + c11 * g1 + c12 * g2) / det
            out[i, 2] = (c02 * g0 + c12 * g1 + c22 * g2) / det


@nb.njit(parallel=True, cache=True)
def fluid_rates_kernel(
    nf,
    x,
    v,
    vt_wall,
    rho,
    prho2,
    vol,
    m,
    offsets,
    indices,
    period,
    kind,
    h,
    c0,
    alpha,
    nu,
    delta,
    diffusion,
    grad_rho,
    walls_in_sph,
    wall_viscous,
    continuity,
    gravity,
    dvdt,
    drhodt,
):
    """Momentum and continuity rates of the ``nf`` fluid particles (module docstring).

    x, v (N, dim), rho (N,), prho2 = p/rho^2, vol = m/rho, m (N,): all particles, fluid first; v of a wall row is the
    wall's own velocity (used in the continuity equation), ``vt_wall`` (N - nf, dim) its
    velocity in the viscous terms. ``alpha`` 0 / ``nu`` 0 switch the artificial / laminar
    viscosity off, ``delta`` 0 the density diffusion; ``diffusion`` 0 is Antuono (uses
    ``grad_rho`` (nf, dim)), 1 Molteni. ``walls_in_sph`` False leaves wall rows out entirely (LJ
    walls); ``wall_viscous`` False omits the viscous terms with walls (free slip).
    ``continuity`` False leaves ``drhodt`` at zero (density by summation).
    Writes dvdt (nf, dim) [m/s^2] including ``gravity`` (dim,), and drhodt (nf,) [kg/m^3/s].
    """
    dim = x.shape[1]
    r2max = 4.0 * h * h
    eta2 = ETA2_ARTIFICIAL * h * h
    eta2l = ETA2_LAMINAR * h * h
    dhc = delta * h * c0
    p0, p1, p2 = periods(period, dim)
    for i in nb.prange(nf):
        xi0, xi1, xi2 = row_point(x, i, dim)
        rhoi = rho[i]
        pri = prho2[i]
        vi0 = v[i, 0]
        vi1 = v[i, 1]
        vi2 = v[i, 2] if dim == 3 else 0.0
        gi0 = grad_rho[i, 0]
        gi1 = grad_rho[i, 1]
        gi2 = grad_rho[i, 2] if dim == 3 else 0.0
        a0 = a1 = a2 = 0.0
        dr = 0.0
        for k in range(offsets[i], offsets[i + 1]):
            j = indices[k]
            wall = j >= nf
            if wall and not walls_in_sph:
                break  # rows are sorted: only wall rows follow
            d0, d1, d2 = separation(xi0, xi1, xi2, x, j, p0, p1, p2, dim)
            r2 = d0 * d0 + d1 * d1 + d2 * d2
            if r2 >= r2max or r2 == 0.0:
                continue
            r = math.sqrt(r2)
            f = kernel_dwdr(kind, r, h, dim) / r  # grad_i W_ij = f x_ij
            rhoj = rho[j]
            mj = m[j]
            vj = vol[j]
            u0 = vi0 - v[j, 0]
            u1 = vi1 - v[j, 1]
            u2 = (vi2 - v[j, 2]) if dim == 3 else 0.0
            if continuity:
                dr += rhoi * vj * f * (u0 * d0 + u1 * d1 + u2 * d2)
                if dhc > 0.0 and not wall:
                    psi = 2.0 * (rhoj - rhoi)
                    if diffusion == ANTUONO:
                        psi += (gi0 + grad_rho[j, 0]) * d0 + (gi1 + grad_rho[j, 1]) * d1
                        if dim == 3:
                            psi += (gi2 + grad_rho[j, 2]) * d2
                    dr -= dhc * psi * f * vj
            coef = -mj * (pri + prho2[j])
            if not wall or wall_viscous:
                if wall:
                    w = j - nf
                    u0 = vi0 - vt_wall[w, 0]
                    u1 = vi1 - vt_wall[w, 1]
                    u2 = (vi2 - vt_wall[w, 2]) if dim == 3 else 0.0
                udx = u0 * d0 + u1 * d1 + u2 * d2
                if alpha > 0.0 and udx < 0.0:
                    mu = h * udx / (r2 + eta2)
                    coef -= mj * (-alpha * c0 * mu / (0.5 * (rhoi + rhoj)))
                if nu > 0.0:
                    lam = mj * nu * (rhoi + rhoj) / (rhoi * rhoj) * f * r2 / (r2 + eta2l)
                    a0 += lam * u0
                    a1 += lam * u1
                    a2 += lam * u2
            a0 += coef * f * d0
            a1 += coef * f * d1
            a2 += coef * f * d2
        dvdt[i, 0] = a0 + gravity[0]
        dvdt[i, 1] = a1 + gravity[1]
        if dim == 3:
            dvdt[i, 2] = a2 + gravity[2]
        drhodt[i] = dr
