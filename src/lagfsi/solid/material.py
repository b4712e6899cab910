"""Materials: an isotropic linear-elastic solid, its Lamé constants and wave speeds (SI)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..core import POSITIVE, Options, Range, option
from ..errors import InputError


@dataclass(frozen=True)
class ElasticSolid(Options):
    """Isotropic linear-elastic solid: a ``[materials.NAME]`` table of a case file with
    ``kind = "elastic"`` (the table's NAME is its ``name``).

    Lamé constants (any elasticity text, e.g. Timoshenko & Goodier):
    lambda = E nu / ((1 + nu)(1 - 2 nu)), G = E / (2 (1 + nu)), K = E / (3 (1 - 2 nu)).
    """

    E: float = option(doc="Young's modulus", unit="Pa", range=POSITIVE)
    nu: float = option(doc="Poisson's ratio", range=Range(-1.0, 0.5, low_open=True, high_open=True))
    rho: float = option(doc="density", unit="kg/m^3", range=POSITIVE)
    name: str = option("solid", "a label used in output (in a case file: the table's NAME)")
    fracture_energy: float | None = option(
        None,
        "G_c, the energy to make a unit area of crack: its bonds break past the critical stretch "
        "it gives (lagfsi.solid.fracture); unset: the material never breaks",
        unit="J/m^2",
        range=POSITIVE,
    )
    critical_stretch: float | None = option(
        None,
        "s0, the bond stretch past which a bond breaks, given directly instead of "
        "fracture_energy (a strength sigma ~ E s0)",
        range=POSITIVE,
    )
    strength_scatter: float = option(
        0.0,
        "w, a scatter of the critical stretch: each particle's s0 is s0 (1 + w (2 U - 1)), U "
        "uniform on [0, 1) drawn from scatter_seed (its bonds break at the smaller of their two "
        "ends'); a flawless material breaks everywhere at once where its stress is uniform (a "
        "ring under pressure), a real one first at its weakest point",
        range=Range(0.0, 0.5, high_open=True),
    )
    scatter_seed: int = option(0, "the seed of strength_scatter's draws (the same seed, the "
                               "same particles: the same strengths)")  # fmt: skip

    def check(self) -> None:
        moduli = (self.lam, self.G, self.K)
        if not (self.G > 0 and all(math.isfinite(v) for v in moduli)):  # E's float limits
            raise InputError(f"{self.table}.E", self.E,
                             f"a modulus whose lambda, G, K are finite and G > 0 at nu = "
                             f"{self.nu:g} (they are {moduli})")  # fmt: skip
        if self.strength_scatter > 0 and not self.breakable:
            raise InputError(f"{self.table}.strength_scatter", self.strength_scatter,
                             "0 for a material that never breaks (give fracture_energy or "
                             "critical_stretch)")  # fmt: skip
        if self.fracture_energy is not None and self.critical_stretch is not None:
            raise InputError(
                f"{self.table}.critical_stretch",
                self.critical_stretch,
                "unset when fracture_energy is given (one criterion per material)",
            )

    @property
    def breakable(self) -> bool:
        """Whether the material's bonds can break (a fracture energy or a critical stretch)."""
        return self.fracture_energy is not None or self.critical_stretch is not None

    def default_table(self) -> str:
        return f"material[{self.name}]"

    @property
    def lam(self) -> float:
        """First Lamé constant lambda [Pa] (3-D and plane strain)."""
        return self.E * self.nu / ((1.0 + self.nu) * (1.0 - 2.0 * self.nu))

    @property
    def G(self) -> float:
        """Shear modulus G [Pa]."""
        return self.E / (2.0 * (1.0 + self.nu))

    @property
    def K(self) -> float:
        """Bulk modulus K [Pa]."""
        return self.E / (3.0 * (1.0 - 2.0 * self.nu))

    def lam_for(self, plane: str) -> float:
        """Lambda to use on the model's tensors [Pa].

        ``plane`` is "3d", "strain" (plane strain: the 3-D lambda on 2x2 tensors) or
        "stress" (plane stress: lambda* = 2 lambda G / (lambda + 2 G)).
        """
        if plane == "stress":
            return 2.0 * self.lam * self.G / (self.lam + 2.0 * self.G)
        return self.lam

    def p_wave_speed(self, plane: str = "3d") -> float:
        """Fastest elastic wave speed c_P = sqrt((lambda + 2G)/rho) [m/s] for the model's mode."""
        return math.sqrt((self.lam_for(plane) + 2.0 * self.G) / self.rho)


#: The paper's steel: E = 207 GPa, nu = 0.3, rho = 7800 kg/m^3.
STEEL = ElasticSolid(E=207e9, nu=0.3, rho=7800.0, name="steel")
