"""How large a case is, from its tables alone: particle counts and memory, nothing built.

``lagfsi info`` uses it for a case too large to build just to describe it, and every run checks
it against the memory the machine has before it builds anything, so that a case that cannot
fit is refused with a message instead of dying in a MemoryError after minutes of filling.

Particle counts are those of :func:`lagfsi.core.fill` (a particle at the centre of every
lattice cell inside a shape): exact up to :data:`MAX_EXACT_CELLS` cells of a shape's bounding
box, above that from every s-th cell along each axis, times s^dim (within a fraction of a
percent for shapes many cells across). Memory is counted particles times the peak bytes per
particle measured by ``benchmarks/run.py`` (docs/benchmarks.md), with a margin, plus the
interpreter's own.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

import numpy as np

from ..case import Case, PointsShape, build_shape
from ..core import Box
from ..errors import InputError
from ..fluid import FluidBuilder

#: Bounding-box cells up to which a shape's particles are counted exactly.
MAX_EXACT_CELLS = 2_000_000
#: Peak bytes per particle, measured (docs/benchmarks.md: 933 for a 3-D solid, 540 for a 2-D
#: one, 490 per fluid particle with its walls, 570 for the coupled vessel), with a 25 % margin.
BYTES_PER_PARTICLE = {("solid", 2): 700, ("solid", 3): 1200, ("fluid", 2): 650, ("fluid", 3): 900}
#: What the order-2 solid (solid.order = 2) adds per particle [bytes], counted from its arrays
#: (M^-1, nq^2 float64; the fit and stress terms, 2 dim nq float64; 6 more bonds of 5 bytes)
#: with the same 25 % margin: 2-D nq = 5, 3-D nq = 9.
ORDER2_BYTES = {2: 500, 3: 1500}
#: What a breakable material adds per particle [bytes] by (dim, order), counted from the
#: arrays (lagfsi.solid.fracture; 30 bytes per bond: the break times, the test marks, the
#: bonds' reference indices and, while a family is compacted, its old and new copies; the
#: copied kernel corrections and the scratch shape tensors), with the same 25 % margin.
FRACTURE_BYTES = {(2, 1): 450, (3, 1): 1250, (2, 2): 850, (3, 2): 2300}
#: The interpreter, numba and the libraries, before any particle [bytes].
BASE_BYTES = 400 * 2**20


def count_particles(shape, dx: float) -> int:
    """How many particles :func:`lagfsi.core.fill` puts in ``shape`` at spacing ``dx`` [m]."""
    lo, hi = (np.asarray(b, float) for b in shape.bounds())
    cells = np.maximum(np.round((hi - lo) / dx), 1).astype(np.int64)
    total = float(np.prod(cells.astype(float)))
    stride = max(1, math.ceil((total / MAX_EXACT_CELLS) ** (1.0 / cells.size)))
    axes = [
        lo[k] + (np.arange(stride // 2, cells[k], stride) + 0.5) * dx for k in range(cells.size)
    ]
    inside = 0
    # one slab of the first axis at a time: no more than MAX_EXACT_CELLS points in memory
    for x0 in axes[0]:
        grid = np.stack(np.meshgrid([x0], *axes[1:], indexing="ij"), axis=-1).reshape(
            -1, cells.size
        )
        inside += int(np.count_nonzero(shape.contains(grid)))
    if stride == 1:
        return inside
    return round(inside * total / float(np.prod([a.size for a in axes])))


@dataclass
class Size:
    """A case's particle counts by kind and its estimated peak memory [bytes]."""

    counts: dict[str, int] = field(default_factory=dict)
    bytes: float = 0.0
    exact: bool = True

    @property
    def particles(self) -> int:
        return sum(self.counts.values())


def _shape_count(spec, field_: str, dim: int, dx: float, case: Case) -> int:
    if isinstance(spec, PointsShape):
        with open(case.folder / spec.file) as fh:
            return sum(1 for line in fh if line.strip() and not line.lstrip().startswith("#"))
    return count_particles(build_shape(spec, field_, dim, dx), dx)


def case_size(case: Case) -> Size:
    """The particle counts and the estimated peak memory of ``case``, from its tables."""
    spec = case.spec
    s = spec.simulation
    dim, dx = s.dim, s.dx
    size = Size()
    if hasattr(spec, "bodies"):  # a solid, or the solid of a coupled case
        n = sum(_shape_count(b.shape, f"case.bodies[{k}].shape", dim, dx, case)
                for k, b in enumerate(spec.bodies))  # fmt: skip
        size.counts["solid"] = n
        size.bytes += n * BYTES_PER_PARTICLE[("solid", dim)]
        solid = getattr(spec, "solid", None)
        order = getattr(solid, "order", 1)
        if order == 2:
            size.bytes += n * ORDER2_BYTES[dim]
        if any(m.breakable for m in spec.materials.values()):
            size.bytes += n * FRACTURE_BYTES[(dim, order)]
    if hasattr(spec, "fluid_bodies"):
        nf = sum(_shape_count(b.shape, f"case.fluid_bodies[{k}].shape", dim, dx, case)
                 for k, b in enumerate(spec.fluid_bodies))  # fmt: skip
        # the open boundaries' buffers start full of fluid (FluidBuilder.build)
        nf += sum(count_particles(Box(tuple(o.lower), tuple(o.upper)), dx)
                  for o in [*spec.inflow, *spec.outflow])  # fmt: skip
        walls = [build_shape(w.shape, f"case.walls[{k}].shape", dim, dx)
                 for k, w in enumerate(spec.walls)]  # fmt: skip
        if spec.tank is not None:
            b = FluidBuilder(dim, dx, spec.liquid)
            periodic = getattr(spec, "periodic", None)
            for axis, name in enumerate("xyz"[:dim]):
                span = getattr(periodic, name, None) if periodic is not None else None
                if span is not None:
                    b.set_periodic(axis, span[0], span[1])
            b.add_tank(spec.tank.lower, spec.tank.upper, layers=spec.tank.layers, top=spec.tank.top)
            h_dx = spec.fluid.h_ratio(dim, coupled=case.physics == "fsi")
            walls += [box for _, box, _ in b.tank_walls(math.ceil(2.0 * h_dx - 1e-9))]
        nw = sum(count_particles(w, dx) for w in walls)
        size.counts.update(fluid=nf, wall=nw)
        size.bytes += (nf + nw) * BYTES_PER_PARTICLE[("fluid", dim)]
    size.bytes += BASE_BYTES
    return size


def available_memory() -> float | None:
    """The memory this process may still take [bytes] (Linux: MemAvailable), or None."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return float(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return None


def check_fits(case: Case) -> Size:
    """Refuse, before anything is built, a case whose estimated memory exceeds what the machine
    has available; returns its size."""
    size = case_size(case)
    avail = available_memory()
    if avail is not None and size.bytes > avail:
        raise InputError(
            "case",
            f"{size.particles:,} particles ({', '.join(f'{v:,} {k}' for k, v in size.counts.items())})",
            f"a case that fits in memory: about {size.bytes / 2**30:.1f} GiB estimated, "
            f"{avail / 2**30:.1f} GiB available (coarsen dx, or run it on a larger machine)",
        )
    return size
