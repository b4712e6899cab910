"""The options of the solid method: the ``[solid]`` table of a case file (one declaration per
option: :mod:`lagfsi.core.options`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from ..core import NON_NEGATIVE, POSITIVE, Options, Range, option
from ..errors import InputError
from .bonds import HORIZON_RANGE
from .correspondence import StrainName


@dataclass(frozen=True)
class SolidOptions(Options):
    """Choices of the solid method: the ``[solid]`` table of a case file (one declaration per
    option: see :mod:`lagfsi.core.options`)."""

    TABLE = "solid"

    model: Literal["correspondence", "pair_bond"] = option(
        "correspondence",
        "the force model: 'correspondence' (any nu: Hooke's law from E and nu through a "
        "kernel-corrected deformation gradient) or 'pair_bond' (the seed paper's central "
        "springs; pins nu to 1/4, 1/3 in plane stress)",
    )
    strain: StrainName = option(
        "svk",
        "the stress law: 'svk' (St Venant-Kirchhoff, finite strain, rotation-safe) or 'linear' "
        "(small strain, small rotations)",
    )
    order: Literal[1, 2] = option(
        1,
        "correspondence only: 1, the deformation gradient exact for affine motion (kernel "
        "correction); 2, a quadratic fit over each family (exact for quadratic motion, at free "
        "surfaces too) with each particle's cube integrated as straining linearly, which makes "
        "bending right at a few particles through a member (needs horizon_dx > 2)",
    )
    horizon_dx: float = option(
        1.99,
        "bond horizon / dx: particles closer than this in the reference state are linked; 1.99 "
        "links each particle to the 3^dim - 1 cubes it touches (face, edge, corner)",
        unit="dx",
        range=HORIZON_RANGE,
    )
    hourglass: float = option(
        0.5,
        "alpha, the weight of the hourglass energy (alpha/4) sum c_ij |F_i X_ij - x_ij|^2; acts "
        "only on non-affine motion (0.5 makes the checkerboard mode as stiff as a short wave)",
        range=NON_NEGATIVE,
    )
    contact_stiffness: float = option(
        1.0,
        "kappa, the penalty of unlinked contact relative to a particle cube's stiffness",
        range=POSITIVE,
    )
    viscosity: float = option(
        0.0,
        "beta, Kelvin-Voigt damping (correspondence only): a viscous stress eta (lambda tr(D) I "
        "+ 2 G D), eta = beta dx / c_P, so the damping ratio is beta omega dx / (2 c_P); the "
        "stable step shrinks by sqrt(1 + beta^2) - beta",
        range=Range(0.0, 0.25),
    )

    def check(self) -> None:
        if self.order == 2 and self.model != "correspondence":
            raise InputError(f"{self.table}.order", self.order, '1 for the "pair_bond" model')
        if self.order == 2 and self.horizon_dx <= 2.0:
            raise InputError(
                f"{self.table}.horizon_dx",
                self.horizon_dx,
                "> 2 with order = 2 (a quadratic fit needs three layers of particles)",
            )
        if self.viscosity > 0 and self.model != "correspondence":
            raise InputError(
                f"{self.table}.viscosity",
                self.viscosity,
                '0 for the "pair_bond" model (no damping there)',
            )
