"""The model: everything that does not change during a run.

Bodies (particles on a lattice, their materials), reference positions, masses, the contact
matrix (bond families), the kernel correction, and the resolved boundary conditions. Built
once by :class:`ModelBuilder`; the state that changes each step lives in
:mod:`lagfsi.solid.state`. Shapes: N particles, dim 2 or 3. SI units.

2-D models are plane strain (default) or plane stress, per unit depth unless a
``thickness`` [m] is given: a particle's volume is dx^2 * thickness and forces are per that
thickness.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field

import numba as nb
import numpy as np

from ..core import (
    CUBIC_SPLINE,
    Box,
    Region,
    fill,
    kernel_w,
    neighbor_csr,
)
from ..errors import InputError, check_positive
from . import conditions as bcs
from . import fracture, quadratic
from . import rigid as rb
from .bonds import build_bonds, shape_tensor_inverse
from .correspondence import hourglass_tensor, weight_classes
from .material import ElasticSolid
from .options import SolidOptions
from .pair_bond import pair_bond_constant

Array = np.ndarray
#: Lattice spacings accepted [m]: from a micrometre-scale lattice to a kilometre.
DX_RANGE = (1e-9, 1e3)


@dataclass
class Body:
    name: str
    points: Array
    material: ElasticSolid
    volume: Array | None = None  # (n,) [m^dim] per particle; None: dx^dim (a lattice cell)


@dataclass
class Model:
    """Static data of a run (see module docstring). Arrays are per particle."""

    dim: int
    plane: str  # "3d" | "strain" | "stress"
    thickness: float  # [m], 1.0 in 3-D
    dx: float  # lattice spacing [m]
    options: SolidOptions
    body_names: list[str]
    materials: list[ElasticSolid]
    X: Array  # (N, dim) reference positions [m]
    body_of: Array  # (N,) int32
    volume: Array  # (N,) [m^3]
    mass: Array  # (N,) [kg]
    size: Array  # (N,) particle side [m], the contact distance
    lam: Array  # (N,) lambda for the model's mode [Pa]
    G: Array  # (N,) [Pa]
    E: Array  # (N,) [Pa]
    p_modulus: Array  # (N,) lambda + 2G for the mode [Pa]
    horizon: float  # [m]
    h: float  # bond kernel smoothing length = horizon / 2 [m]
    bond_offsets: Array  # (N+1,) int64
    bond_indices: Array  # (M,) int32
    Kinv: Array  # (N, dim, dim) inverse reference shape tensor [1/m^2]
    hourglass_moment: Array  # (N, dim, dim) C_i of the hourglass energy (solid.hourglass_tensor)
    # order 2 (solid.quadratic): M_i^-1 of the quadratic fit (N, nq, nq), (0, nq, nq) else, and
    # each particle's fitted order (N,) int8: 2, or 1 where its family is too flat
    fit_Minv: Array
    fit_order: Array
    weight_table: Array  # (K,) the distinct bond kernel weights w [1/m^dim] (solid.bond_weights)
    weight_class: Array  # (M,) uint8/16 or int32: bond k's weight is weight_table[weight_class[k]]
    pair_c: Array  # (N,) calibrated bond constant; pair_bond only (else empty)
    pair_beta: float  # face-bond factor making the pair-bond lattice isotropic
    nu_pinned: float | None  # the Poisson ratio the pair-bond lattice is pinned to
    normals: Array  # (N, dim) outward unit normal estimate (0 in the interior)
    constraints: list[bcs.Constraint] = field(default_factory=list)
    #: the ghost particles of the conditions at a face (solid.conditions); None if none
    ghosts: bcs.Ghosts | None = None
    loads: list[bcs.Load] = field(default_factory=list)
    # (N, dim) [m/s^2] body-force acceleration; (0, dim) when no BodyForce is given
    body_accel: Array = field(default_factory=lambda: np.zeros((0, 0)))
    regions: dict[str, Array] = field(default_factory=dict)
    rigid: list[rb.RigidBody] = field(default_factory=list)  # rigid bodies (lagfsi.solid.rigid)
    # fracture (lagfsi.solid.fracture): (N,) each particle's critical bond stretch s0, inf
    # where its material cannot break, and its material's G_c [J/m^2] (nan where not given;
    # s0 is then resolved from it by lagfsi.solid.criterion when a Simulation is made);
    # both (0,) when no material can break
    critical_stretch: Array = field(default_factory=lambda: np.zeros(0))
    fracture_energy: Array = field(default_factory=lambda: np.zeros(0))
    # (N,) each particle's factor on s0 from its material's strength_scatter (1 without)
    strength_factor: Array = field(default_factory=lambda: np.zeros(0))
    # (N,) bool: the particle lost a bond to a pre-crack (its face); (0,) without pre-cracks
    precrack_face: Array = field(default_factory=lambda: np.zeros(0, bool))

    @property
    def breakable(self) -> bool:
        """Whether any bond can break (a material with a fracture criterion)."""
        return self.critical_stretch.shape[0] > 0

    @property
    def face_bond2(self) -> float:
        """Squared length [m^2] below which a bond is a face bond (for the pair-bond factor)."""
        return (1.01 * self.dx) ** 2

    @property
    def second_order(self) -> bool:
        """Whether the forces are order 2's (solid.order = 2, lagfsi.solid.quadratic)."""
        return self.fit_Minv.shape[0] > 0

    @property
    def reach(self) -> int:
        """How many lattice layers a bond family reaches: ceil(horizon/dx) - 1."""
        return int(np.ceil(self.options.horizon_dx - 1e-9)) - 1

    @property
    def n(self) -> int:
        return self.X.shape[0]

    @property
    def contact_stiffness(self) -> Array:
        """Per-particle contact penalty k_i [N/m] (see :mod:`lagfsi.solid.contact`)."""
        return (
            self.options.contact_stiffness
            * self.p_modulus
            * self.size ** (self.dim - 2)
            * self.thickness
        )

    def region(self, name: str) -> Array:
        """Particle indices of a named region used by a boundary condition or added by name."""
        if name not in self.regions:
            raise InputError("region", name, f"one of {sorted(self.regions)}")
        return self.regions[name]

    def describe(self) -> str:
        nb = int(self.bond_offsets[-1])
        mode = "3-D" if self.dim == 3 else f"2-D plane {self.plane}, thickness {self.thickness} m"
        text = (
            f"{self.n} particles in {len(self.body_names)} bodies ({mode}), dx = {self.dx:g} m, "
            f"{nb} bond entries ({nb / max(self.n, 1):.1f} per particle), solid model "
            f"{self.options.model}/{self.options.strain}, horizon {self.options.horizon_dx:g} dx"
        )
        if self.second_order:
            low = int(np.count_nonzero(self.fit_order < 2))
            text += (
                f", order 2 ({low} particles with a family too flat for it fall back to order 1)"
            )
        if self.breakable:
            parts = []
            for k, mat in enumerate(self.materials):
                s0 = self.critical_stretch[self.body_of == k]
                if s0.size and np.isfinite(s0[0]):
                    src = f"G_c {mat.fracture_energy:g} J/m^2" if mat.fracture_energy else "given"
                    if mat.strength_scatter > 0:
                        src += f", scattered +-{mat.strength_scatter:g}"
                    parts.append(f"{self.body_names[k]} s0 = {s0[0]:.4g} ({src})")
            text += "; bonds break: " + ", ".join(parts)
        if self.rigid:
            parts = [
                f"{r.name} ({type(r.shape).__name__}, {type(r.motion).__name__.lower()}, "
                f"kappa_r {r.contact.stiffness:g}, mu {r.contact.friction:g})"
                for r in self.rigid
            ]
            text += "; rigid bodies: " + ", ".join(parts)
        return text


class ModelBuilder:
    """Collects bodies and boundary conditions, then :meth:`build` makes the Model.

    ``dim``: 2 or 3. ``dx``: lattice spacing [m]. ``plane``: for dim 2, "strain" or "stress".
    ``thickness``: 2-D depth [m] (default 1: forces per unit depth).
    """

    def __init__(self, dim: int, dx: float, plane: str = "strain", thickness: float = 1.0) -> None:
        if dim not in (2, 3):
            raise InputError("dim", dim, "2 or 3")
        self.dim = dim
        self.dx = check_positive("dx", dx)
        if not DX_RANGE[0] <= self.dx <= DX_RANGE[1]:
            # outside this range particle volumes (dx^dim) under- or overflow float64 sums
            raise InputError(
                "dx", dx, f"a lattice spacing between {DX_RANGE[0]:g} m and {DX_RANGE[1]:g} m"
            )
        if dim == 2 and plane not in ("strain", "stress"):
            raise InputError("plane", plane, '"strain" or "stress" for a 2-D model')
        self.plane = plane if dim == 2 else "3d"
        self.thickness = check_positive("thickness", thickness) if dim == 2 else 1.0
        self.bodies: list[Body] = []
        self.conditions: list = []
        self.named_regions: list[Region] = []
        self.rigid_specs: list[tuple] = []
        self.precracks: list[fracture.Precrack] = []

    def add_body(self, name: str, shape, material: ElasticSolid) -> ModelBuilder:
        """Fill ``shape`` (a geometry shape) with particles of ``material``."""
        points = fill(shape, self.dx)
        return self.add_points(name, points, material)

    def add_box(
        self,
        name: str,
        counts: Sequence[int],
        material: ElasticSolid,
        origin: Sequence[float] | None = None,
    ) -> ModelBuilder:
        """A box of ``counts`` particles per direction with its lower corner at ``origin`` [m]."""
        if len(counts) != self.dim:
            raise InputError(f"body[{name}].counts", counts, f"{self.dim} integers")
        return self.add_body(name, Box.from_counts(counts, self.dx, origin), material)

    def add_points(
        self, name: str, points: Array, material: ElasticSolid, volume: Array | None = None
    ) -> ModelBuilder:
        """A body from explicit particle centres (n, dim) [m] about dx apart; ``volume`` (n,)
        [m^dim] each particle's own volume (per unit thickness in 2-D), e.g. the cells of a
        body-fitted (polar) arrangement; default dx^dim."""
        if not isinstance(material, ElasticSolid):
            raise InputError(f"body[{name}].material", material, "an ElasticSolid")
        if any(b.name == name for b in self.bodies):
            raise InputError("body.name", name, "a name not used by another body")
        pts = np.asarray(points, float)
        if pts.ndim != 2 or pts.shape[1] != self.dim:
            raise InputError(
                f"body[{name}].points", pts.shape, f"an array of shape (n, {self.dim})"
            )
        if pts.shape[0] == 0:
            raise InputError(f"body[{name}]", "no particles", "a body with at least one particle")
        if not np.all(np.isfinite(pts)):
            raise InputError(f"body[{name}].points", "non-finite", "finite coordinates in m")
        vol = None
        if volume is not None:
            vol = np.asarray(volume, float)
            if vol.shape != (pts.shape[0],) or not np.all(np.isfinite(vol) & (vol > 0)):
                raise InputError(
                    f"body[{name}].volume", vol.shape, f"{pts.shape[0]} positive volumes (m^dim)"
                )
            ratio = vol / self.dx**self.dim
            if np.any((ratio < 0.5) | (ratio > 2.0)):
                raise InputError(
                    f"body[{name}].volume",
                    float(vol[np.argmax(np.abs(np.log(ratio)))]),
                    f"volumes within a factor 2 of dx^dim = {self.dx**self.dim:g} (the bond "
                    "family and contact sizes assume particles about dx apart)",
                )
        self.bodies.append(Body(name, pts, material, vol))
        return self

    def add_rigid(
        self,
        name: str,
        shape,
        motion: rb.Prescribed | rb.Free | None = None,
        contact: rb.RigidContact | None = None,
    ) -> ModelBuilder:
        """A rigid body (:mod:`lagfsi.solid.rigid`): ``shape`` (RigidDisk, RigidSphere, RigidCylinder,
        HalfSpace, RigidBox, ParticleRigid), ``motion`` (Prescribed, default: held in place; or
        Free) and ``contact`` options (RigidContact: penalty stiffness, friction)."""
        taken = [b.name for b in self.bodies] + [r[0] for r in self.rigid_specs]
        if not isinstance(name, str) or name in taken:
            raise InputError("rigid.name", name, "a name not used by another body")
        rb.resolve(name, shape, motion, contact, self.dim)  # checks now, resolves in build
        self.rigid_specs.append((name, shape, motion, contact))
        return self

    def add(self, condition) -> ModelBuilder:
        """Add a boundary condition (Displacement, Velocity, Traction, Pressure, BodyForce)."""
        self.conditions.append(condition)
        return self

    def add_precrack(self, crack: fracture.Precrack) -> ModelBuilder:
        """A crack present at the start: no bond forms across it (:class:`Precrack`)."""
        crack.checked(self.dim)
        self.precracks.append(crack)
        return self

    def add_region(self, region: Region) -> ModelBuilder:
        """Name a region for output (reactions, section averages) without a condition on it."""
        self.named_regions.append(region)
        return self

    def build(self, options: SolidOptions | None = None) -> Model:
        opts = options or SolidOptions()
        if not self.bodies:
            raise InputError("bodies", [], "at least one body")
        X = np.ascontiguousarray(np.concatenate([b.points for b in self.bodies]))
        body_of = np.concatenate(
            [np.full(b.points.shape[0], k, np.int32) for k, b in enumerate(self.bodies)]
        )
        self._check_overlap(X, body_of)
        names = [b.name for b in self.bodies]
        mats = [b.material for b in self.bodies]
        n = X.shape[0]
        vol = self.thickness * np.concatenate(
            [
                np.full(b.points.shape[0], self.dx**self.dim) if b.volume is None else b.volume
                for b in self.bodies
            ]
        )
        rho = np.array([m.rho for m in mats])[body_of]
        lam = np.array([m.lam_for(self.plane) for m in mats])[body_of]
        G = np.array([m.G for m in mats])[body_of]
        E = np.array([m.E for m in mats])[body_of]
        horizon = opts.horizon_dx * self.dx
        h = 0.5 * horizon
        offsets, indices = build_bonds(X, body_of, horizon)
        uncut = np.diff(offsets)
        offsets, indices = fracture.cut_bonds(X, offsets, indices, self.precracks)
        precrack_face = np.diff(offsets) < uncut if self.precracks else np.zeros(0, bool)
        lonely = np.flatnonzero(np.diff(offsets) == 0)
        if lonely.size:
            raise InputError(
                f"particle {int(lonely[0])}",
                X[lonely[0]].tolist(),
                "a particle linked to at least one other",
            )
        # the kernel correction is needed by the correspondence forces and, for strain output,
        # by the pair-bond model too
        Kinv = shape_tensor_inverse(X, vol, offsets, indices, h)
        hourglass_moment = hourglass_tensor(X, vol, offsets, indices, E, h)
        weight_table, weight_class = weight_classes(X, offsets, indices, h)
        if opts.model == "correspondence" and opts.order == 2:
            fit_Minv, fit_order = quadratic.fit_inverse(X, vol, offsets, indices, self.dx)
        else:
            fit_Minv = np.zeros((0, quadratic.n_basis(self.dim), quadratic.n_basis(self.dim)))
            fit_order = np.ones(n, np.int8)
        pair_c = np.zeros(0)
        pair_beta = 1.0
        nu_pinned = None
        if opts.model == "pair_bond":
            for mat in mats:
                pinned = 1 / 3 if self.plane == "stress" else 1 / 4
                if abs(mat.nu - pinned) > 1e-3:
                    warnings.warn(
                        f"solid.model = 'pair_bond' pins Poisson's ratio to {pinned:.4g} (central "
                        f"forces obey the Cauchy relation lambda = G); material {mat.name!r} asks "
                        f"for nu = {mat.nu:g}, which this model cannot give. Use 'correspondence'.",
                        stacklevel=2,
                    )
            cs = [
                pair_bond_constant(self.dim, self.plane, m.E, h, vol[0], self.dx, horizon)
                for m in mats
            ]
            pair_c = np.array([c for c, _, _ in cs])[body_of]
            pair_beta = cs[0][1]
            nu_pinned = cs[0][2]
        model = Model(
            dim=self.dim,
            plane=self.plane,
            thickness=self.thickness,
            dx=self.dx,
            options=opts,
            body_names=names,
            materials=mats,
            X=X,
            body_of=body_of,
            volume=vol,
            mass=rho * vol,
            size=np.full(n, self.dx),
            lam=lam,
            G=G,
            E=E,
            p_modulus=lam + 2 * G,
            horizon=horizon,
            h=h,
            bond_offsets=offsets,
            bond_indices=indices,
            Kinv=Kinv,
            hourglass_moment=hourglass_moment,
            fit_Minv=fit_Minv,
            fit_order=fit_order,
            weight_table=weight_table,
            weight_class=weight_class,
            pair_c=pair_c,
            pair_beta=pair_beta,
            nu_pinned=nu_pinned,
            normals=_normals(X, vol, offsets, indices, h),
            body_accel=np.zeros((0, self.dim)),
            precrack_face=precrack_face,
        )
        if any(mat.breakable for mat in mats) and opts.order == 2:
            warnings.warn(
                "solid.order = 2 with a breakable material: particles that lose bonds fall back "
                "to the linear fit; order 2 shattered the Kalthoff-Winkler plate where order 1 "
                "did not (docs/validation.md §12.4). Order 1 is the validated choice.",
                stacklevel=2,
            )
        if any(mat.breakable for mat in mats):
            s0 = [np.inf if not m.breakable else m.critical_stretch or np.nan for m in mats]
            model.critical_stretch = np.array(s0, float)[body_of]
            model.fracture_energy = np.array([m.fracture_energy or np.nan for m in mats])[body_of]
            model.strength_factor = fracture.strength_factors(mats, body_of)
        self._resolve_conditions(model)
        model.rigid = [rb.resolve(*spec, self.dim) for spec in self.rigid_specs]
        _check_rigid_overlap(model)
        return model

    def _check_overlap(self, X: Array, body_of: Array) -> None:
        offsets, indices = neighbor_csr(X, 0.5 * self.dx)
        row = np.repeat(np.arange(X.shape[0]), np.diff(offsets))
        clash = np.flatnonzero(body_of[row] != body_of[indices])
        if clash.size:
            i, j = int(row[clash[0]]), int(indices[clash[0]])
            raise InputError(
                "bodies",
                f"{self.bodies[body_of[i]].name!r} and {self.bodies[body_of[j]].name!r}",
                f"bodies that do not overlap (particles {i} and {j} are closer than dx/2)",
            )

    def _resolve_conditions(self, model: Model) -> None:
        names = model.body_names
        particle_area = self.dx ** (self.dim - 1) * self.thickness
        taken = np.zeros((model.n, self.dim), bool)
        for region in self.named_regions:
            model.regions[region.name] = region.select(model.X, model.body_of, names)
        for c in self.conditions:
            if isinstance(c, bcs.BodyForce):
                g = np.asarray(c.acceleration, float)
                if g.shape != (self.dim,) or not np.all(np.isfinite(g)):
                    raise InputError(
                        "body_force.acceleration",
                        c.acceleration,
                        f"{self.dim} finite numbers (m/s^2)",
                    )
                sel = (
                    np.ones(model.n, bool)
                    if c.body is None
                    else model.body_of == _body_index(names, c.body)
                )
                if model.body_accel.shape[0] != model.n:  # the first body force
                    model.body_accel = np.zeros((model.n, self.dim))
                model.body_accel[sel] += g
                continue
            if not isinstance(c, (bcs.Displacement, bcs.Velocity, bcs.Traction, bcs.Pressure)):
                raise InputError(
                    "condition",
                    type(c).__name__,
                    "Displacement, Velocity, Traction, Pressure or BodyForce",
                )
            idx = c.region.select(model.X, model.body_of, names)
            model.regions[c.region.name] = idx
            if isinstance(c, (bcs.Displacement, bcs.Velocity)):
                con = bcs.resolve_kinematic(c, model.X, idx, self.dx, model.body_of)
                # a ghost's free components follow its mirror: the condition takes them all
                mask = con.mask if con.mirror is None else np.ones_like(con.mask)
                clash = taken[idx] & mask
                if clash.any():
                    i = int(idx[np.flatnonzero(clash.any(axis=1))[0]])
                    raise InputError(
                        f"condition on region {c.region.name!r}",
                        f"particle {i}",
                        "at most one condition per displacement component",
                    )
                taken[idx] |= mask
                model.constraints.append(con)
            else:
                model.loads.append(bcs.resolve_load(c, idx, particle_area, model.normals))
        model.ghosts = bcs.Ghosts.of(model.constraints)
        if model.ghosts is not None and model.options.model != "correspondence":
            raise InputError(
                'condition at = "face"', model.options.model,
                'the correspondence solid model (pair bonds: at = "particles")',
            )  # fmt: skip
        if model.ghosts is not None:
            bad = np.flatnonzero(taken[model.ghosts.mirror].any(axis=1))
            if bad.size:
                g, m = int(model.ghosts.idx[bad[0]]), int(model.ghosts.mirror[bad[0]])
                raise InputError(
                    'condition at = "face"',
                    f"particle {g} mirrors particle {m}, which a condition holds",
                    "a body deep enough that every mirror particle is free",
                )


def _check_rigid_overlap(model: Model) -> None:
    """Refuse a set-up where a particle centre starts inside a rigid body (a deeper overlap
    than a cube's half-size: almost certainly a mistake, and a violent first step)."""
    from .rigid_contact import rigid_contact_forces

    f = np.zeros_like(model.X)
    pt = np.zeros_like(model.X)
    for body in model.rigid:
        eye = np.eye(model.dim)
        rigid_contact_forces(
            model.X, np.zeros(model.n), np.ones(model.n), 1.0, 0.0, body.kind, body.params,
            body.members, body.bound, body.x0, eye, model.X, body.x0, eye,
            np.zeros((0, model.dim)), f, pt,
        )  # fmt: skip
        inside = np.flatnonzero(np.linalg.norm(f, axis=1) > 0)
        if inside.size:
            i = int(inside[0])
            raise InputError(
                f"rigid[{body.name}]",
                f"particle {i} at {model.X[i].tolist()} starts inside it",
                "a rigid body that no particle centre is inside at t = 0",
            )


def _body_index(names: list[str], name: str) -> int:
    if name not in names:
        raise InputError("body", name, f"one of {names}")
    return names.index(name)


@nb.njit(parallel=True, cache=True)
def _normals(X, volume, offsets, indices, h):
    """Outward normal estimate n_i ~ -sum_j V_j w_ij X_ij, normalised; 0 where it vanishes
    (interior particles, where the sum cancels to round-off). A gather loop: no (M, dim)
    temporaries, which would dominate the peak memory of a large build."""
    n, dim = X.shape
    out = np.zeros((n, dim))
    for i in nb.prange(n):
        s = np.zeros(3)
        wmax = 0.0
        for k in range(offsets[i], offsets[i + 1]):
            j = indices[k]
            r2 = 0.0
            for a in range(dim):
                r2 += (X[j, a] - X[i, a]) ** 2
            w = kernel_w(CUBIC_SPLINE, np.sqrt(r2), h, dim)
            wmax = max(wmax, w)
            for a in range(dim):
                s[a] -= volume[j] * w * (X[j, a] - X[i, a])
        mag = np.sqrt(s[0] ** 2 + s[1] ** 2 + s[2] ** 2)
        if mag > 1e-8 * volume[i] * wmax * h:
            for a in range(dim):
                out[i, a] = s[a] / mag
    return out
