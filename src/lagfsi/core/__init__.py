"""Shared by every physics: smoothing kernels, neighbour search, pair geometry, shapes and
regions. Imports nothing of solid/, fluid/ or fsi/."""

from .geometry import (
    Annulus,
    Box,
    Cylinder,
    Difference,
    Disk,
    Polygon,
    Region,
    Union,
    all_region,
    box_region,
    face_region,
    fill,
    slab_region,
)
from .kernels import (
    CUBIC_SPLINE,
    KERNELS,
    WENDLAND_C2,
    kernel_dwdr,
    kernel_grad_factor,
    kernel_sigma,
    kernel_value,
    kernel_w,
    kernel_w_many,
)
from .neighbors import (
    MAX_BLOCKS,
    brute_force_csr,
    brute_force_csr_periodic,
    max_move2,
    minimum_image,
    neighbor_csr,
    neighbor_csr_periodic,
)
from .pairs import periods, row_point, separation

__all__ = [
    "Annulus", "Box", "Cylinder", "Difference", "Disk", "Polygon", "Region", "Union",
    "all_region", "box_region", "face_region", "fill", "slab_region",
    "CUBIC_SPLINE", "KERNELS", "WENDLAND_C2", "kernel_dwdr", "kernel_grad_factor",
    "kernel_sigma", "kernel_value", "kernel_w", "kernel_w_many",
    "MAX_BLOCKS", "brute_force_csr", "brute_force_csr_periodic", "max_move2", "minimum_image",
    "neighbor_csr", "neighbor_csr_periodic",
    "periods", "row_point", "separation",
]  # fmt: skip
