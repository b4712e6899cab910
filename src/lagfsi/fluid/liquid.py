"""A weakly-compressible liquid and its equation of state (EOS).

The WCSPH method's choices are :class:`~lagfsi.fluid.options.FluidOptions`; the equations and
their pair kernels are in :mod:`lagfsi.fluid.sph`.
EOS          linear  p = K (rho/rho0 - 1) + p_b        (K = rho0 c0^2)
             Tait    p = (K/gamma) ((rho/rho0)^gamma - 1) + p_b   (Batchelor 1967; Monaghan 1994)

SI units: positions m, velocities m/s, densities kg/m^3, pressures Pa, masses kg (per metre of
depth in 2-D).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numba as nb
import numpy as np

from ..errors import InputError, as_number, check_positive

Array = np.ndarray

EOS_KINDS = {"linear": 0, "tait": 1}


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


@nb.njit(parallel=True, cache=True)
def eos_fill(rho, p, n, rho0, K, gamma, p_b, kind, clamp):
    """p[i] = EOS(rho[i]) for the first ``n`` particles; with ``clamp`` no pressure below p_b
    (the EOS at max(rho, rho0), Hughes & Graham 2010)."""
    for i in nb.prange(n):
        p[i] = eos_pressure(max(rho[i], rho0) if clamp else rho[i], rho0, K, gamma, p_b, kind)


@nb.njit(parallel=True, cache=True)
def volumes(m, rho, p, vol, prho2):
    """vol = m / rho [m^3] and prho2 = p / rho^2 [Pa m^6/kg^2] of every particle, once per
    evaluation, so that the pair loops divide less."""
    for i in nb.prange(m.shape[0]):
        vol[i] = m[i] / rho[i]
        prho2[i] = p[i] / (rho[i] * rho[i])
