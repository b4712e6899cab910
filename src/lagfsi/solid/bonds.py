"""The contact matrix: each solid particle's bond family in the reference configuration.

Particles of the same body closer than the horizon ``delta`` in the reference configuration
are linked (the paper's "fused" particles, seed §3). The links never change during a run and
are the only pairs that carry tension. Stored as CSR ``(offsets (N+1,), indices (M,))`` with
sorted rows, so that :func:`is_linked` is a binary search. The influence weight of a bond is
the cubic-spline kernel ``w(|X_ij|)`` with ``h = delta / 2`` (support = horizon).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from ..core import CUBIC_SPLINE, Range, kernel_w, neighbor_csr
from ..errors import InputError

Array = np.ndarray


def build_bonds(X: Array, body_of: Array, horizon: float) -> tuple[Array, Array]:
    """Bond families: pairs of the same body with ``|X_j - X_i| < horizon`` [m].

    ``X``: reference positions (N, dim) [m]; ``body_of``: body index per particle (N,).
    Returns CSR (offsets int64 (N+1,), indices int32 (M,)), rows sorted, symmetric.
    """
    offsets, indices = neighbor_csr(X, horizon)
    row = np.repeat(np.arange(X.shape[0]), np.diff(offsets))
    keep = body_of[row] == body_of[indices]
    new_offsets = np.zeros_like(offsets)
    np.cumsum(np.bincount(row[keep], minlength=X.shape[0]), out=new_offsets[1:])
    return new_offsets, np.ascontiguousarray(indices[keep])


@nb.njit(parallel=True, cache=True)
def _shape_tensors(X, volume, offsets, indices, h):
    n, dim = X.shape
    K = np.zeros((n, dim, dim))
    for i in nb.prange(n):
        for k in range(offsets[i], offsets[i + 1]):
            j = indices[k]
            r2 = 0.0
            for a in range(dim):
                r2 += (X[j, a] - X[i, a]) ** 2
            w = kernel_w(CUBIC_SPLINE, np.sqrt(r2), h, dim) * volume[j]
            for a in range(dim):
                for b in range(dim):
                    K[i, a, b] += w * (X[j, a] - X[i, a]) * (X[j, b] - X[i, b])
    return K


def shape_tensor_inverse(
    X: Array, volume: Array, offsets: Array, indices: Array, h: float
) -> Array:
    """Inverse of the reference shape tensor K_i = sum_j V_j w_ij X_ij (x) X_ij, (N, dim, dim) [1/m^2].

    This is the kernel correction that makes the deformation gradient exact for any affine
    motion, also at free surfaces (Bonet & Lok 1999; Silling et al. 2007, eq. 53).
    Raises InputError naming the particle if a family is too flat to invert (a body one
    particle thick, or a particle with no bonds).
    """
    K = _shape_tensors(X, volume, offsets, indices, h)
    dim = X.shape[1]
    scale = np.einsum("nii->n", K) / dim
    with np.errstate(divide="ignore", invalid="ignore", over="ignore", under="ignore"):
        try:
            cond = np.linalg.cond(K / np.where(scale > 0, scale, 1.0)[:, None, None])
        except np.linalg.LinAlgError:  # non-finite entries: every family is suspect
            cond = np.full(K.shape[0], np.inf)
    bad = np.flatnonzero(~(scale > 0) | ~np.isfinite(cond) | (cond > 1e8))
    if bad.size:
        i = int(bad[0])
        raise InputError(
            f"particle {i} at {X[i].tolist()}",
            f"{int(offsets[i + 1] - offsets[i])} bonds",
            "a bond family that spans every direction: make each body at least 2 particles "
            "thick in every direction, or raise the horizon",
        )
    return np.ascontiguousarray(np.linalg.inv(K))


@nb.njit(cache=True, inline="always")
def is_linked(offsets: Array, indices: Array, i: int, j: int) -> bool:
    """True if j is in i's bond family (binary search in the sorted row)."""
    lo = offsets[i]
    hi = offsets[i + 1]
    while lo < hi:
        mid = (lo + hi) // 2
        v = indices[mid]
        if v == j:
            return True
        if v < j:
            lo = mid + 1
        else:
            hi = mid
    return False


#: Horizons accepted, in units of dx: they must reach the nearest neighbours and stay local.
HORIZON_RANGE = Range(1.0, 4.0, low_open=True)
