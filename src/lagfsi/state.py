"""The state: what changes every step. Struct of arrays, SI units.

u (N, dim) displacement from the reference position [m] (current position x = X + u; storing
u keeps tiny strains exact in float64), v (N, dim) velocity [m/s], t time [s], step count.
The work arrays (deformation gradient, stresses, forces) are recomputed from u each step and
are kept here so that output and results can read the last evaluation.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

Array = np.ndarray


@dataclass
class State:
    u: Array  # (N, dim) [m]
    v: Array  # (N, dim) [m/s]
    t: float = 0.0  # [s]
    step: int = 0
    H: Array = field(default_factory=lambda: np.zeros((0, 0, 0)))  # (N, dim, dim) grad u = F - I
    P: Array = field(
        default_factory=lambda: np.zeros((0, 0, 0))
    )  # (N, dim, dim) 1st PK stress [Pa]
    A: Array = field(default_factory=lambda: np.zeros((0, 0, 0)))  # (N, dim, dim) P K^-1 [Pa/m^2]
    f_int: Array = field(default_factory=lambda: np.zeros((0, 0)))  # (N, dim) bond forces [N]
    f_contact: Array = field(
        default_factory=lambda: np.zeros((0, 0))
    )  # (N, dim) contact forces [N]
    f_ext: Array = field(
        default_factory=lambda: np.zeros((0, 0))
    )  # (N, dim) loads + body force [N]
    a: Array = field(default_factory=lambda: np.zeros((0, 0)))  # (N, dim) acceleration [m/s^2]

    @classmethod
    def at_rest(cls, n: int, dim: int) -> State:
        z = np.zeros((n, dim))
        zz = np.zeros((n, dim, dim))
        return cls(
            u=z.copy(),
            v=z.copy(),
            H=zz.copy(),
            P=zz.copy(),
            A=zz.copy(),
            f_int=z.copy(),
            f_contact=z.copy(),
            f_ext=z.copy(),
            a=z.copy(),
        )

    def positions(self, X: Array) -> Array:
        """Current positions x = X + u [m], (N, dim)."""
        return X + self.u

    @property
    def force(self) -> Array:
        """Total force on each particle [N], (N, dim)."""
        return self.f_int + self.f_contact + self.f_ext

    def copy(self) -> State:
        return State(
            **{k: (v.copy() if isinstance(v, np.ndarray) else v) for k, v in self.__dict__.items()}
        )
