"""Shapes filled with a particle lattice, and regions that select particles.

A shape answers ``contains(points) -> bool mask`` and ``bounds()``; :func:`fill` puts a
particle at the centre of every lattice cell (side ``dx``) whose centre is inside. New shapes
need only those two methods. Regions select particles by their *reference* position.
All lengths in metres; points are arrays of shape (N, dim).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from ..errors import InputError, check_positive

Array = np.ndarray
#: The largest lattice a body may be cut from (2e8 cells: 4.8 GB of 3-D float64 coordinates).
MAX_LATTICE_CELLS = 2e8


@runtime_checkable
class Shape(Protocol):
    """What a shape answers (module docstring): a region of space in m."""

    def bounds(self) -> tuple[Array, Array]:
        """(lower, upper) corners (dim,) [m] of a box that holds the shape."""
        ...

    def contains(self, points: Array) -> Array:
        """(N,) bool: which of the points (N, dim) [m] are inside."""
        ...


@dataclass(frozen=True)
class Box:
    """Axis-aligned box from ``lower`` to ``upper`` [m] (2 or 3 components)."""

    lower: Sequence[float]
    upper: Sequence[float]

    def __post_init__(self) -> None:
        lo, hi = np.asarray(self.lower, float), np.asarray(self.upper, float)
        if lo.shape != hi.shape or lo.ndim != 1 or lo.size not in (2, 3):
            raise InputError("box.lower/upper", (self.lower, self.upper), "2 or 3 coordinates each")
        if not np.all(np.isfinite(lo)) or not np.all(np.isfinite(hi)) or np.any(hi <= lo):
            raise InputError("box.upper", self.upper, f"finite and greater than lower={self.lower}")

    @classmethod
    def from_counts(
        cls, counts: Sequence[int], dx: float, origin: Sequence[float] | None = None
    ) -> Box:
        """A box exactly ``counts[k]`` particles of side ``dx`` long in direction k."""
        dx = check_positive("dx", dx)
        n = np.asarray(counts)
        if n.ndim != 1 or n.size not in (2, 3) or np.any(n < 1) or not np.all(n == n.astype(int)):
            raise InputError("counts", counts, "2 or 3 integers >= 1")
        lo = np.zeros(n.size) if origin is None else np.asarray(origin, float)
        return cls(tuple(lo), tuple(lo + n * dx))

    def bounds(self) -> tuple[Array, Array]:
        return np.asarray(self.lower, float), np.asarray(self.upper, float)

    def contains(self, points: Array) -> Array:
        lo, hi = self.bounds()
        return np.all((points >= lo) & (points <= hi), axis=1)


@dataclass(frozen=True)
class Disk:
    """Disk (2-D) or ball (3-D) of ``radius`` [m] about ``centre``."""

    centre: Sequence[float]
    radius: float

    def bounds(self) -> tuple[Array, Array]:
        c = np.asarray(self.centre, float)
        return c - self.radius, c + self.radius

    def contains(self, points: Array) -> Array:
        r2 = np.sum((points - np.asarray(self.centre, float)) ** 2, axis=1)
        return r2 <= self.radius**2


@dataclass(frozen=True)
class Annulus:
    """Ring (2-D) or spherical shell (3-D) between ``inner`` and ``outer`` radius [m]."""

    centre: Sequence[float]
    inner: float
    outer: float

    def bounds(self) -> tuple[Array, Array]:
        c = np.asarray(self.centre, float)
        return c - self.outer, c + self.outer

    def contains(self, points: Array) -> Array:
        r2 = np.sum((points - np.asarray(self.centre, float)) ** 2, axis=1)
        return (r2 >= self.inner**2) & (r2 <= self.outer**2)


@dataclass(frozen=True)
class Cylinder:
    """3-D circular cylinder: axis along ``axis`` (0, 1, 2), base centre ``base`` [m],
    ``radius`` and ``length`` [m]."""

    base: Sequence[float]
    axis: int
    radius: float
    length: float

    def bounds(self) -> tuple[Array, Array]:
        c = np.asarray(self.base, float)
        lo, hi = c - self.radius, c + self.radius
        lo[self.axis], hi[self.axis] = c[self.axis], c[self.axis] + self.length
        return lo, hi

    def contains(self, points: Array) -> Array:
        d = points - np.asarray(self.base, float)
        along = d[:, self.axis]
        d[:, self.axis] = 0.0
        return (np.sum(d * d, axis=1) <= self.radius**2) & (along >= 0) & (along <= self.length)


@dataclass(frozen=True)
class Polygon:
    """2-D simple polygon with ``vertices`` [(x, y), ...] [m] (even-odd rule)."""

    vertices: Sequence[Sequence[float]]

    def bounds(self) -> tuple[Array, Array]:
        v = np.asarray(self.vertices, float)
        return v.min(axis=0), v.max(axis=0)

    def contains(self, points: Array) -> Array:
        v = np.asarray(self.vertices, float)
        x, y = points[:, 0], points[:, 1]
        inside = np.zeros(points.shape[0], bool)
        for k in range(v.shape[0]):  # ray casting along +x
            (x1, y1), (x2, y2) = v[k], v[(k + 1) % v.shape[0]]
            crosses = (y1 > y) != (y2 > y)
            with np.errstate(divide="ignore", invalid="ignore"):
                x_cross = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
            inside ^= crosses & (x < x_cross)
        return inside


@dataclass(frozen=True)
class Union:
    """Points inside any of ``parts``."""

    parts: Sequence

    def bounds(self) -> tuple[Array, Array]:
        b = [p.bounds() for p in self.parts]
        return np.min([lo for lo, _ in b], axis=0), np.max([hi for _, hi in b], axis=0)

    def contains(self, points: Array) -> Array:
        return np.any([p.contains(points) for p in self.parts], axis=0)


@dataclass(frozen=True)
class Difference:
    """Points inside ``base`` and inside none of ``minus``."""

    base: object
    minus: Sequence

    def bounds(self) -> tuple[Array, Array]:
        return self.base.bounds()

    def contains(self, points: Array) -> Array:
        out = self.base.contains(points)
        for m in self.minus:
            out &= ~m.contains(points)
        return out


def fill(shape, dx: float) -> Array:
    """Particle centres [m], shape (N, dim): lattice cells of side ``dx`` centred inside ``shape``.

    The lattice is anchored at ``shape.bounds()[0]`` so that a box of n*dx gets exactly n
    particles per side. Raises InputError if no particle falls inside.
    """
    dx = check_positive("dx", dx)
    lo, hi = shape.bounds()
    cells = np.maximum(np.round((hi - lo) / dx), 1)
    if np.prod(cells) > MAX_LATTICE_CELLS:
        raise InputError(
            "body.shape",
            shape,
            f"a shape spanning at most {MAX_LATTICE_CELLS:.0e} lattice "
            f"cells of dx = {dx} m (this one spans {np.prod(cells):.3g})",
        )
    counts = cells.astype(int)
    axes = [lo[k] + (np.arange(counts[k]) + 0.5) * dx for k in range(lo.size)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, lo.size)
    points = grid[shape.contains(grid)]
    if points.shape[0] == 0:
        raise InputError(
            "body.shape", shape, f"a shape that holds at least one particle of dx={dx}"
        )
    return np.ascontiguousarray(points)


# ---------------------------------------------------------------------------------------------
# Regions: selections of particles by reference position


@dataclass(frozen=True)
class Region:
    """A named selection of particles by reference position.

    ``predicate(X) -> bool mask`` over the reference positions X, shape (N, dim).
    ``body`` (optional) restricts the selection to one body's particles. ``face``: (axis,
    side) for the outer layers of a face (:func:`face_region`), whose face is the plane between
    them and the rest of the body; None for any other region.
    """

    name: str
    predicate: Callable[[Array], Array]
    body: str | None = None
    face: tuple[int, str] | None = None

    def select(self, X: Array, body_of: Array, body_names: Sequence[str]) -> Array:
        """Indices of the selected particles; raises InputError if it selects none."""
        candidates = np.arange(X.shape[0])
        if self.body is not None:
            if self.body not in body_names:
                raise InputError(
                    f"region[{self.name}].body", self.body, f"one of {list(body_names)}"
                )
            candidates = np.flatnonzero(body_of == list(body_names).index(self.body))
        # The predicate sees only the candidates, so "the outermost layer" means the body's own.
        idx = candidates[np.asarray(self.predicate(X[candidates]), bool)]
        if idx.size == 0:
            raise InputError(
                f"region[{self.name}]", self.name, "a region that selects at least one particle"
            )
        return idx


def box_region(
    name: str, lower: Sequence[float], upper: Sequence[float], body: str | None = None
) -> Region:
    """Particles whose reference position lies in the closed box [lower, upper] [m]."""
    lo, hi = np.asarray(lower, float), np.asarray(upper, float)
    return Region(name, lambda X: np.all((X >= lo) & (X <= hi), axis=1), body)


def slab_region(name: str, axis: int, lo: float, hi: float, body: str | None = None) -> Region:
    """Particles with ``lo <= X[:, axis] <= hi`` [m]."""
    return Region(name, lambda X: (X[:, axis] >= lo) & (X[:, axis] <= hi), body)


def face_region(
    name: str,
    axis: int,
    side: str,
    depth: int = 1,
    dx: float | None = None,
    body: str | None = None,
) -> Region:
    """The outermost ``depth`` particle layers on the ``side`` ("min"/"max") of ``axis``.

    Needs the lattice spacing ``dx`` [m] to know what one layer is.
    """
    if side not in ("min", "max"):
        raise InputError(f"region[{name}].side", side, '"min" or "max"')
    if dx is None:
        raise InputError(f"region[{name}].dx", dx, "the lattice spacing in metres")

    def predicate(X: Array) -> Array:
        c = X[:, axis]
        if side == "min":
            return c <= c.min() + (depth - 0.5) * dx
        return c >= c.max() - (depth - 0.5) * dx

    return Region(name, predicate, body, face=(axis, side))


def all_region(name: str = "all", body: str | None = None) -> Region:
    """Every particle (of ``body`` if given)."""
    return Region(name, lambda X: np.ones(X.shape[0], bool), body)
