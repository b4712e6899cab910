"""The choices of the WCSPH method (:class:`FluidOptions`); equations in :mod:`lagfsi.fluid.sph`."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..core.kernels import KERNELS
from ..errors import InputError, as_number, check_positive

DENSITY_KINDS = ("continuity", "summation")
DIFFUSION_KINDS = ("antuono", "molteni")
WALL_KINDS = ("adami", "lennard_jones")
WALL_VISCOSITY = ("no_slip", "free_slip")
VISCOSITY_KINDS = ("artificial", "laminar", "both")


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
    wall_guard: with Adami walls, push a fluid particle off any fixed wall particle closer than
        r_g = sqrt(dim) dx / 2 (:func:`lagfsi.walls.wall_guard_forces`): the last line of
        defence against a particle sinking into the gaps of the wall lattice, which the
        extrapolated wall pressure alone does not stop (measured: the elastic gate's pool
        at the far end wall). In a settled tank no particle comes that close (the run is
        bit-for-bit the same); in the dam break it catches the front's tip at the floor.
        On by default.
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
    wall_guard: bool = True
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
        for name in ("wall_guard", "clamp_pressure"):
            if not isinstance(getattr(self, name), bool):
                raise InputError(f"fluid_options.{name}", getattr(self, name), "true or false")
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
