"""Shared by every physics: smoothing kernels, neighbour search, pair geometry, shapes and
regions, and the declaration of options (:mod:`lagfsi.core.options`). Imports nothing of
solid/, fluid/ or fsi/."""

from .geometry import (
    Annulus,
    Box,
    Cylinder,
    Difference,
    Disk,
    Polygon,
    Region,
    Shape,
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
    KernelName,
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
from .options import (
    NON_NEGATIVE,
    POSITIVE,
    Options,
    Range,
    convert,
    describe_fields,
    from_table,
    option,
)
from .pairs import periods, row_point, separation
from .stepping import Stepper

__all__ = [
    "Annulus", "Box", "Cylinder", "Difference", "Disk", "Polygon", "Region", "Shape", "Union",
    "all_region", "box_region", "face_region", "fill", "slab_region",
    "CUBIC_SPLINE", "KERNELS", "WENDLAND_C2", "kernel_dwdr", "kernel_grad_factor",
    "kernel_sigma", "kernel_value", "kernel_w", "kernel_w_many",
    "MAX_BLOCKS", "brute_force_csr", "brute_force_csr_periodic", "max_move2", "minimum_image",
    "neighbor_csr", "neighbor_csr_periodic",
    "NON_NEGATIVE", "POSITIVE", "Options", "Range", "convert", "describe_fields", "from_table",
    "option", "Stepper", "KernelName",
    "periods", "row_point", "separation",
]  # fmt: skip
