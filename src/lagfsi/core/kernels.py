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
import typing
from typing import Literal

import numba as nb
import numpy as np

CUBIC_SPLINE = 0
WENDLAND_C2 = 1
#: The kernels by name, as options take them.
KernelName = Literal["cubic_spline", "wendland_c2"]
KERNELS = dict(zip(typing.get_args(KernelName), (CUBIC_SPLINE, WENDLAND_C2), strict=True))


@nb.njit(cache=True, inline="always")
def kernel_sigma(kind: int, h: float, dim: int) -> float:
    """The normalisation sigma_d [1/m^dim] of the kernel at smoothing length ``h`` [m].

    Pair loops compute it (and 1/h) once, outside the loop: per pair, its divisions cost more
    than the rest of a light kernel.
    """
    if kind == CUBIC_SPLINE:
        return 10.0 / (7.0 * math.pi * h * h) if dim == 2 else 1.0 / (math.pi * h * h * h)
    return 7.0 / (4.0 * math.pi * h * h) if dim == 2 else 21.0 / (16.0 * math.pi * h * h * h)


@nb.njit(cache=True, inline="always")
def kernel_value(kind: int, r: float, inv_h: float, sigma: float) -> float:
    """W(r) from 1/h [1/m] and ``sigma`` = :func:`kernel_sigma` (module docstring)."""
    q = r * inv_h
    if q >= 2.0:
        return 0.0
    if kind == CUBIC_SPLINE:
        if q < 1.0:
            return sigma * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
        t = 2.0 - q
        return sigma * 0.25 * t * t * t
    t = 1.0 - 0.5 * q
    return sigma * t * t * t * t * (2.0 * q + 1.0)


@nb.njit(cache=True, inline="always")
def kernel_grad_factor(kind: int, r: float, inv_h: float, sigma: float) -> float:
    """(dW/dr) / r [1/m^(dim+2)], so that grad_i W_ij = factor x_ij; zero for r >= 2h.

    Cubic spline: sigma (-3 + 2.25 q) / h^2 (q < 1), -0.75 sigma (2 - q)^2 / (q h^2) (q >= 1);
    Wendland C2: -5 sigma (1 - q/2)^3 / h^2. Finite at r = 0 (the Wendland form divides by
    nothing, the cubic spline's inner branch neither).
    """
    q = r * inv_h
    if q >= 2.0:
        return 0.0
    s = sigma * inv_h * inv_h
    if kind == CUBIC_SPLINE:
        if q < 1.0:
            return s * (-3.0 + 2.25 * q)
        t = 2.0 - q
        return -0.75 * s * t * t / q
    t = 1.0 - 0.5 * q
    return -5.0 * s * t * t * t


@nb.njit(cache=True, inline="always")
def kernel_w(kind: int, r: float, h: float, dim: int) -> float:
    """Kernel value W(r, h) in ``dim`` dimensions (``kind`` from KERNELS)."""
    return kernel_value(kind, r, 1.0 / h, kernel_sigma(kind, h, dim))


@nb.njit(cache=True, inline="always")
def kernel_dwdr(kind: int, r: float, h: float, dim: int) -> float:
    """Radial derivative dW/dr of :func:`kernel_w`."""
    return r * kernel_grad_factor(kind, r, 1.0 / h, kernel_sigma(kind, h, dim))


@nb.njit(cache=True)
def kernel_w_many(kind: int, r, h: float, dim: int):
    """W(r, h) for an array of distances ``r`` (M,)."""
    out = np.empty(r.shape[0])
    for k in range(r.shape[0]):
        out[k] = kernel_w(kind, r[k], h, dim)
    return out
