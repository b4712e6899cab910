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
from typing import Literal

import numba as nb
import numpy as np

from ..core import NON_NEGATIVE, POSITIVE, Options, option
from ..errors import InputError

Array = np.ndarray

EOS_KINDS = {"linear": 0, "tait": 1}


@dataclass(frozen=True)
class Fluid(Options):
    """A weakly-compressible liquid: the ``[liquid]`` table of a case file. Give the bulk
    modulus K or the sound speed c0 (K = rho0 c0^2), not both; the other is derived."""

    rho0: float = option(1000.0, "reference density", unit="kg/m^3", range=POSITIVE)
    K: float | None = option(None, "bulk modulus at rho0 (or give c0)", unit="Pa", range=POSITIVE)
    c0: float | None = option(
        None,
        "sound speed at rho0 (or give K); an artificial value >= 10 x the fastest flow speed "
        "keeps the step large while the density varies by ~1 % (Monaghan 1994)",
        unit="m/s",
        range=POSITIVE,
    )
    nu: float = option(
        0.0, "kinematic viscosity of the laminar (Morris) term; water 1e-6", unit="m^2/s",
        range=NON_NEGATIVE,
    )  # fmt: skip
    eos: Literal["linear", "tait"] = option(
        "linear", "equation of state: 'linear' or 'tait' (module docstring)"
    )
    gamma: float = option(7.0, "Tait exponent (7 for water)", range=POSITIVE)
    p_background: float = option(
        0.0, "background pressure p_b, the EOS pressure at rho0", unit="Pa"
    )
    name: str = option("fluid", "a label used in output")

    def default_table(self) -> str:
        return f"fluid[{self.name}]"

    def check(self) -> None:
        if (self.K is None) == (self.c0 is None):
            raise InputError(
                f"{self.table}.K/c0", (self.K, self.c0), "exactly one of K [Pa] or c0 [m/s]"
            )
        if self.K is not None:
            object.__setattr__(self, "c0", math.sqrt(self.K / self.rho0))
        else:
            object.__setattr__(self, "K", self.rho0 * self.c0 * self.c0)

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


#: Water with its real bulk modulus (docs/validation.md): rho0 = 1000 kg/m^3, K = 2.15 GPa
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
