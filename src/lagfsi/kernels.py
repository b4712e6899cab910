"""Smoothing kernels W(r, h) [1/m^dim] and their radial derivatives dW/dr [1/m^(dim+1)].

Cubic spline (the paper's eq. 4; Monaghan & Lattanzio 1985), support 2h:
    W = sigma_d * (1 - 1.5 q^2 + 0.75 q^3)  for 0 <= q < 1
    W = sigma_d * 0.25 (2 - q)^3            for 1 <= q < 2,     q = r/h,
    sigma_2 = 10/(7 pi h^2), sigma_3 = 1/(pi h^3).
Wendland C2 (Wendland 1995; Dehnen & Aly 2012), support 2h:
    W = alpha_d (1 - q/2)^4 (2q + 1),  alpha_2 = 7/(4 pi h^2), alpha_3 = 21/(16 pi h^3).
Both integrate to one over their support (tested).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

CUBIC_SPLINE = 0
WENDLAND_C2 = 1
KERNELS = {"cubic_spline": CUBIC_SPLINE, "wendland_c2": WENDLAND_C2}


@nb.njit(cache=True, inline="always")
def kernel_w(kind: int, r: float, h: float, dim: int) -> float:
    """Kernel value W(r, h) in ``dim`` dimensions (``kind`` from KERNELS)."""
    q = r / h
    if q >= 2.0:
        return 0.0
    if kind == CUBIC_SPLINE:
        sigma = 10.0 / (7.0 * math.pi * h * h) if dim == 2 else 1.0 / (math.pi * h * h * h)
        if q < 1.0:
            return sigma * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
        t = 2.0 - q
        return sigma * 0.25 * t * t * t
    alpha = 7.0 / (4.0 * math.pi * h * h) if dim == 2 else 21.0 / (16.0 * math.pi * h * h * h)
    t = 1.0 - 0.5 * q
    return alpha * t * t * t * t * (2.0 * q + 1.0)


@nb.njit(cache=True, inline="always")
def kernel_dwdr(kind: int, r: float, h: float, dim: int) -> float:
    """Radial derivative dW/dr of :func:`kernel_w`."""
    q = r / h
    if q >= 2.0:
        return 0.0
    if kind == CUBIC_SPLINE:
        sigma = 10.0 / (7.0 * math.pi * h * h) if dim == 2 else 1.0 / (math.pi * h * h * h)
        if q < 1.0:
            return sigma * (-3.0 * q + 2.25 * q * q) / h
        t = 2.0 - q
        return -sigma * 0.75 * t * t / h
    alpha = 7.0 / (4.0 * math.pi * h * h) if dim == 2 else 21.0 / (16.0 * math.pi * h * h * h)
    t = 1.0 - 0.5 * q
    return alpha * (-5.0 * q) * t * t * t / h


@nb.njit(cache=True)
def kernel_w_many(kind: int, r, h: float, dim: int):
    """W(r, h) for an array of distances ``r`` (M,)."""
    out = np.empty(r.shape[0])
    for k in range(r.shape[0]):
        out[k] = kernel_w(kind, r[k], h, dim)
    return out
