"""WCSPH pair kernels: density summation, the renormalised density gradient, and the rates.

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
EOS          linear or Tait, p(rho) (:mod:`lagfsi.fluid.liquid`).

All kernels are gather loops over CSR rows whose entries are sorted ascending, so that fluid
neighbours (indices < n_fluid) come before wall ones; each particle writes only its own slot.
Each pair kernel is built by a factory for one ``dim`` (2 or 3) and ``periodic`` (any period
> 0), the rates pass also for its kernel, diffusion, viscosity and walls: numba compiles these
as constants and folds their branches out of the pair loop, and 1/h and the kernel's
normalisation are computed once per call. Measured on 80k 2-D particles, one thread: the
density-gradient pass 2.6x and the rates pass 1.7x faster than loops that test them per pair
(the README's Benchmarks). Each version is compiled once and cached on disk (numba keys the
cache on the closure's constants).
SI units: positions m, velocities m/s, densities kg/m^3, pressures Pa, masses kg (per metre of
depth in 2-D).
"""

from __future__ import annotations

import functools
import math

import numba as nb

from ..core import kernel_grad_factor, kernel_sigma, kernel_value, periods, row_point, separation
from .shifting import CLUMP_R, shift_direction

#: Regularisation of 1/r^2 in the artificial (Monaghan: 0.01) and laminar viscosity, times h^2.
ETA2_ARTIFICIAL = 0.01
ETA2_LAMINAR = 0.001
#: |det L^-1| below which the renormalised density gradient is set to zero (too few neighbours).
MIN_RENORMALISATION_DET = 1e-2
#: Density diffusion of the rates kernel (module docstring).
NO_DIFFUSION, MOLTENI, ANTUONO = 0, 1, 2

# ---------------------------------------------------------------------------------------------
# Rate kernels


@functools.cache
def density_summation_kernel(dim: int, periodic: bool):
    """The density-summation pass for ``dim`` (2 or 3) and ``periodic`` (module docstring)."""

    @nb.njit(parallel=True, cache=True)
    def density_summation(nf, x, m, offsets, indices, period, kind, h, with_walls, rho_out):
        """rho_i = m_i W(0) + sum_j m_j W_ij [kg/m^3] for the ``nf`` fluid particles.

        Wall neighbours count when ``with_walls`` (Adami walls are SPH particles; LJ walls are not).
        """
        r2max = 4.0 * h * h
        inv_h = 1.0 / h
        sigma = kernel_sigma(kind, h, dim)
        w0 = kernel_value(kind, 0.0, inv_h, sigma)
        p0 = p1 = p2 = 0.0  # constants unless periodic: the minimum-image branches fold away
        if periodic:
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
                    s += m[j] * kernel_value(kind, math.sqrt(r2), inv_h, sigma)
            rho_out[i] = s

    return density_summation


@functools.cache
def density_gradient_kernel(dim: int, periodic: bool):
    """The density-gradient pass for ``dim`` (2 or 3) and ``periodic`` (module docstring)."""

    @nb.njit(parallel=True, cache=True)
    def density_gradient(nf, x, rho, vol, offsets, indices, period, kind, h, out):
        """Renormalised density gradient <grad rho>_i [kg/m^4] (Antuono et al. 2010), fluid j only.

        Set to zero where the renormalisation matrix is near-singular (a particle with too few
        neighbours, e.g. a splash), which turns the Antuono correction into the Molteni form there.
        """
        r2max = 4.0 * h * h
        inv_h = 1.0 / h
        sigma = kernel_sigma(kind, h, dim)
        p0 = p1 = p2 = 0.0  # constants unless periodic: the minimum-image branches fold away
        if periodic:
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
                vf = vol[j] * kernel_grad_factor(kind, math.sqrt(r2), inv_h, sigma)  # V_j (dW/dr)/r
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

    return density_gradient


@functools.cache
def rates_kernel(
    dim: int,
    periodic: bool,
    kind: int,
    continuity: bool,
    diffusion: int,
    artificial: bool,
    laminar: bool,
    walls_in_sph: bool,
    wall_viscous: bool,
    shifting: bool = False,
):
    """The rates pass for one scheme, all its choices compile-time constants (module docstring):

    ``dim`` 2 or 3; ``periodic`` any period > 0; ``kind`` the kernel (lagfsi.core.kernels.KERNELS);
    ``continuity`` False leaves drhodt at zero (density by summation); ``diffusion`` NO_DIFFUSION,
    MOLTENI or ANTUONO (this one reads ``grad_rho``); ``artificial`` / ``laminar`` the Monaghan /
    Morris viscosity; ``walls_in_sph`` False leaves wall rows out entirely (Lennard-Jones walls);
    ``wall_viscous`` False omits the viscous terms with walls (free slip); ``shifting`` also
    sums each particle's shift direction and free-surface indicator over the same pairs
    (:mod:`lagfsi.fluid.shifting`: the shift is applied after the step, at these positions).
    Tested against a flag
    per pair at run time, this is 25 % faster for the dam break (80k particles, one thread).
    """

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
        h,
        c0,
        alpha,
        nu,
        delta,
        grad_rho,
        gravity,
        dvdt,
        drhodt,
        dx,
        shift_dir,
        lam_out,
    ):
        """Momentum and continuity rates of the ``nf`` fluid particles (module docstring).

        x, v (N, dim), rho (N,), prho2 = p/rho^2, vol = m/rho, m (N,): all particles, fluid
        first; v of a wall row is the wall's own velocity (used in the continuity equation), ``vt_wall`` (N - nf, dim) its
        velocity in the viscous terms. ``alpha``: the Monaghan coefficient, ``nu`` [m^2/s] the
        laminar viscosity, ``delta`` the diffusion coefficient; ``grad_rho`` (nf, dim) [kg/m^4]
        the renormalised density gradient (Antuono diffusion only).
        Writes dvdt (nf, dim) [m/s^2] including ``gravity`` (dim,), and drhodt (nf,) [kg/m^3/s];
        with shifting, shift_dir (nf, dim) [1/m] and lam_out (nf,) (``dx`` [m] the spacing).
        """
        r2max = 4.0 * h * h
        inv_h = 1.0 / h
        sigma = kernel_sigma(kind, h, dim)
        eta2 = ETA2_ARTIFICIAL * h * h
        eta2l = ETA2_LAMINAR * h * h
        dhc = delta * h * c0
        inv_w_dx = 1.0 / kernel_value(kind, dx, inv_h, sigma) if shifting else 0.0
        p0 = p1 = p2 = 0.0  # constants unless periodic: the minimum-image branches fold away
        if periodic:
            p0, p1, p2 = periods(period, dim)
        for i in nb.prange(nf):
            xi0, xi1, xi2 = row_point(x, i, dim)
            g0 = g1 = g2 = c0s = c1s = c2s = 0.0  # shifting's sums (shifting.shift_direction)
            b00 = b01 = b02 = b11 = b12 = b22 = 0.0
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
                f = kernel_grad_factor(kind, r, inv_h, sigma)  # grad_i W_ij = f x_ij
                rhoj = rho[j]
                mj = m[j]
                vj = vol[j]
                if shifting:
                    vf = vj * f
                    ratio = kernel_value(kind, r, inv_h, sigma) * inv_w_dx
                    ratio2 = ratio * ratio
                    vc = vf * (1.0 + CLUMP_R * ratio2 * ratio2)  # shifting.CLUMP_N = 4
                    g0 += vc * d0
                    g1 += vc * d1
                    c0s += vf * d0
                    c1s += vf * d1
                    b00 -= vf * d0 * d0
                    b01 -= vf * d0 * d1
                    b11 -= vf * d1 * d1
                    if dim == 3:  # in 2-D d2 = 0: the sums stay 0 (LLVM keeps x * 0.0)
                        g2 += vc * d2
                        c2s += vf * d2
                        b02 -= vf * d0 * d2
                        b12 -= vf * d1 * d2
                        b22 -= vf * d2 * d2
                u0 = vi0 - v[j, 0]
                u1 = vi1 - v[j, 1]
                u2 = (vi2 - v[j, 2]) if dim == 3 else 0.0
                if continuity:
                    dr += rhoi * vj * f * (u0 * d0 + u1 * d1 + u2 * d2)
                    if diffusion != NO_DIFFUSION and not wall:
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
                    if artificial and udx < 0.0:
                        # -m_j Pi_ij with mu = h udx / (r^2 + eta^2): one division, not two
                        coef += mj * alpha * c0 * h * udx / ((r2 + eta2) * 0.5 * (rhoi + rhoj))
                    if laminar:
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
            if shifting:
                s0, s1, s2, lam_i = shift_direction(
                    g0, g1, g2, c0s, c1s, c2s, b00, b01, b02, b11, b12, b22, dim
                )
                shift_dir[i, 0] = s0
                shift_dir[i, 1] = s1
                if dim == 3:
                    shift_dir[i, 2] = s2
                lam_out[i] = lam_i

    return fluid_rates_kernel
