"""The fluid's model (static data) and its state (what changes each step).

A :class:`FluidModel` holds what does not change (masses, h, kernel, EOS, wall particles and
their shapes, gravity, the periodic box, the open boundaries); a :class:`FluidState` what does
(positions, velocities, densities, pressures, rates). :class:`lagfsi.fluid.builder.FluidBuilder`
makes the model from :mod:`lagfsi.core.geometry` shapes. Running them is
:mod:`lagfsi.fluid.simulation`.

Particle order: fluid particles first (rows 0..n_fluid-1, re-sorted by cell at every
neighbour-list rebuild; ``state.ids`` keeps each one's number, the builder's order and then
particles created by an inflow), then the wall particles (never moved, never re-sorted). With
open boundaries the state's fluid count changes (rows created and deleted at rebuilds);
``model.n_fluid`` is the count at the start. SI units; 2-D models are per metre of depth.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..errors import InputError
from .liquid import Fluid
from .open_boundary import OpenBoundary, Zones
from .options import FluidOptions

Array = np.ndarray


@dataclass
class FluidModel:
    """Static data of a fluid run (module docstring). N = n_fluid + n_wall particles."""

    dim: int
    dx: float  # particle spacing [m]
    h: float  # smoothing length [m]
    fluid: Fluid
    options: FluidOptions
    n_fluid: int
    mass: Array  # (N,) [kg] in the builder's order (state.mass follows the re-sorted rows)
    wall_x: Array  # (n_wall, dim) wall particle positions [m]
    wall_v: Array  # (n_wall, dim) wall velocities [m/s]
    wall_a: Array  # (n_wall, dim) initial wall accelerations [m/s^2] (state.wall_acc)
    wall_names: list[str]
    wall_shapes: list  # the geometry shapes the walls fill (for leak detection)
    wall_of: Array  # (n_wall,) index into wall_names
    wall_volume: Array  # (n_wall,) each wall particle's volume [m^dim] (its cell; dx^dim)
    gravity: Array  # (dim,) body-force acceleration [m/s^2]
    lower: Array  # (dim,) periodic box lower corner [m]
    period: Array  # (dim,) periodic box length [m], 0 where not periodic
    x_init: Array  # (n_fluid, dim) initial fluid positions [m]
    v_init: Array  # (n_fluid, dim) [m/s]
    rho_init: Array  # (n_fluid,) [kg/m^3]
    lj_D: float  # eq. 7 strength D [m^2/s^2]
    lj_r0: float  # eq. 7 range r0 [m]
    n_solid_wall: int = 0  # wall rows, last, that are an FSI solid's particles
    guard_solid: bool = False  # the wall guard acts on those too (CouplingOptions.guard_solid)
    #: inflow and outflow buffers (lagfsi.fluid.open_boundary); n_fluid then counts the rows at
    #: the start, the state's own count changes as particles enter and leave
    open_boundaries: list[OpenBoundary] = field(default_factory=list)
    zone_init: Array | None = None  # (n_fluid,) int8: 0 domain, k + 1 buffer of boundary k
    #: a pump (lagfsi.fluid.step.pump): (n_fluid,) each particle's mass rate [kg/s; kg/(m s)
    #: per unit thickness in 2-D] in the builder's order, None without one
    mass_rate: Array | None = None
    pump_until: Array | None = None  # (n_fluid,) [s] when each particle's pump stops

    @cached_property
    def zones(self) -> Zones:
        """The open boundaries as the kernels take them."""
        return Zones(self.open_boundaries, self.dx)

    @property
    def particle_mass(self) -> float:
        """A lattice particle's mass at the reference density, rho0 dx^dim [kg]."""
        return self.fluid.rho0 * self.dx**self.dim

    @property
    def n_wall(self) -> int:
        return self.wall_x.shape[0]

    @property
    def n(self) -> int:
        return self.n_fluid + self.n_wall

    @property
    def periodic(self) -> bool:
        """True if any axis is periodic (the pair kernels compile the minimum image only then)."""
        return bool(np.any(self.period > 0.0))

    @property
    def walls_in_sph(self) -> bool:
        return self.options.wall == "adami"

    def describe(self) -> str:
        o, f = self.options, self.fluid
        per = [a for a in range(self.dim) if self.period[a] > 0]
        return (
            f"{self.n_fluid} fluid + {self.n_wall} wall particles ({self.dim}-D), dx = {self.dx:g} m,"
            f" h = {self.h:g} m ({o.kernel}), rho0 = {f.rho0:g} kg/m^3, c0 = {f.c0:.4g} m/s "
            f"({f.eos} EOS, K = {f.K:.4g} Pa), density by {o.density}, delta = {o.delta:g} "
            f"({o.diffusion}), viscosity {o.viscosity} (alpha = {o.alpha:g}, nu = {f.nu:g}), "
            f"walls {o.wall}/{o.wall_viscosity}"
            + (f", periodic along axes {per}" if per else "")
            + "".join(f", {b.describe()}" for b in self.open_boundaries)
        )


@dataclass
class FluidState:
    """What changes each step. Rows: fluid (sorted by cell), then walls (see module docstring)."""

    x: Array  # (N, dim) positions [m]
    v: Array  # (N, dim) velocities [m/s]; wall rows: the walls' velocities
    rho: Array  # (N,) densities [kg/m^3]; wall rows: extrapolated (Adami)
    p: Array  # (N,) pressures [Pa]; wall rows: extrapolated (Adami)
    a: Array  # (n_fluid, dim) accelerations [m/s^2]
    drho: Array  # (n_fluid,) density rates [kg/m^3/s]
    vt_wall: Array  # (n_wall, dim) wall velocity in the viscous terms [m/s]
    wall_acc: Array  # (n_wall, dim) wall accelerations [m/s^2] (Adami's g - a_w; FSI moves them)
    mass: Array  # (N,) particle masses [kg], rows as x (fluid rows re-sorted with them)
    grad_rho: Array  # (n_fluid, dim) renormalised density gradient [kg/m^4]
    ids: Array  # (n_fluid,) original fluid particle numbers
    t: float = 0.0
    step: int = 0
    dt: float = 0.0  # the last step's size [s]
    work_v: Array = field(default_factory=lambda: np.zeros((0, 0)))
    work_rho: Array = field(default_factory=lambda: np.zeros(0))
    work_vol: Array = field(default_factory=lambda: np.zeros(0))  # (N,) m / rho
    work_prho2: Array = field(default_factory=lambda: np.zeros(0))  # (N,) p / rho^2
    #: with shifting (fluid.shifting; empty without): (n_fluid, dim) the last rates pass's
    #: shift direction [1/m] and (n_fluid,) its free-surface indicator lambda
    work_shift: Array = field(default_factory=lambda: np.zeros((0, 0)))
    work_lam: Array = field(default_factory=lambda: np.zeros(0))
    #: open boundaries (lagfsi.fluid.open_boundary): (n_fluid,) int8 each row's zone (0 the
    #: domain, k + 1 boundary k's buffer, -1 leaving) and the buffer particle it owes (k + 1,
    #: else 0); (n_boundaries,) the net mass that entered the domain through each [kg]
    zone: Array = field(default_factory=lambda: np.zeros(0, np.int8))
    spawn: Array = field(default_factory=lambda: np.zeros(0, np.int8))
    open_mass: Array = field(default_factory=lambda: np.zeros(0))
    next_id: int = 0  # the id the next particle created gets

    def __post_init__(self) -> None:
        nf = self.ids.shape[0]
        if self.zone.shape != (nf,):  # a state made by hand: every row in the domain
            self.zone = np.zeros(nf, np.int8)
        if self.spawn.shape != (nf,):
            self.spawn = np.zeros(nf, np.int8)
        self.next_id = max(self.next_id, nf)

    @classmethod
    def initial(cls, model: FluidModel) -> FluidState:
        nf, nw, dim = model.n_fluid, model.n_wall, model.dim
        x = np.ascontiguousarray(np.concatenate([model.x_init, model.wall_x]))
        v = np.ascontiguousarray(np.concatenate([model.v_init, model.wall_v]))
        rho = np.concatenate([model.rho_init, np.full(nw, model.fluid.rho0)])
        return cls(
            x=x,
            v=v,
            rho=rho,
            p=model.fluid.pressure(rho),
            a=np.zeros((nf, dim)),
            drho=np.zeros(nf),
            vt_wall=model.wall_v.copy(),
            wall_acc=model.wall_a.copy(),
            mass=model.mass.copy(),
            ids=np.arange(nf, dtype=np.int32),  # each row's particle number
            zone=(np.zeros(nf, np.int8) if model.zone_init is None else model.zone_init.copy()),
            spawn=np.zeros(nf, np.int8),
            open_mass=np.zeros(len(model.open_boundaries)),
            next_id=nf,
            **cls.work_arrays(nf, nf + nw, dim),
        )

    @staticmethod
    def work_arrays(nf: int, n: int, dim: int) -> dict[str, Array]:
        """The :attr:`WORK` arrays, zeroed, for ``nf`` fluid rows of ``n`` in ``dim``-D."""
        return {
            "grad_rho": np.zeros((nf, dim)),
            "work_v": np.zeros((nf, dim)),
            "work_rho": np.zeros(nf),
            "work_vol": np.zeros(n),
            "work_prho2": np.zeros(n),
        }

    @property
    def n_fluid(self) -> int:
        return self.ids.shape[0]

    def copy(self) -> FluidState:
        return FluidState(
            **{k: (v.copy() if isinstance(v, np.ndarray) else v) for k, v in self.__dict__.items()}
        )

    #: Work arrays that every step writes before it reads them: a rollback snapshot leaves them
    #: out (58 bytes per particle in 2-D).
    WORK = ("grad_rho", "work_v", "work_rho", "work_vol", "work_prho2", "work_shift", "work_lam")

    def _kept(self) -> dict:
        """Copies of everything but the :attr:`WORK` arrays."""
        return {
            k: (v.copy() if isinstance(v, np.ndarray) else v)
            for k, v in self.__dict__.items()
            if k not in self.WORK
        }

    def snapshot(self, into: FluidState | None = None) -> FluidState:
        """A copy without the :attr:`WORK` arrays (empty there): what a rollback needs. The
        rates of the last evaluation (a, drho) are kept, so :meth:`restored` continues exactly.

        ``into``: an earlier snapshot of this state to overwrite in place (same shapes), so that
        two snapshots never coexist: at ~90 bytes per particle that would be the run's peak.
        """
        if into is not None and all(
            getattr(into, k).shape == v.shape
            for k, v in self.__dict__.items()
            if isinstance(v, np.ndarray) and k not in self.WORK
        ):
            for k, v in self.__dict__.items():
                if k in self.WORK:
                    continue
                if isinstance(v, np.ndarray):
                    np.copyto(getattr(into, k), v)
                else:
                    setattr(into, k, v)
            return into
        empty = {k: np.zeros((0,) + getattr(self, k).shape[1:]) for k in self.WORK}
        return FluidState(**self._kept(), **empty)

    def restored(self) -> FluidState:
        """A full state from a :meth:`snapshot`: its copy with the work arrays allocated."""
        nf, n, dim = self.ids.shape[0], self.x.shape[0], self.x.shape[1]
        return FluidState(**self._kept(), **self.work_arrays(nf, n, dim))

    #: The scalars a checkpoint keeps, with their types.
    SCALARS = {"t": float, "step": int, "dt": float, "next_id": int}
    #: The arrays with a row per fluid particle, and those with one per particle (fluid, then
    #: walls): with open boundaries a checkpoint's fluid count may differ from the start's.
    FLUID_ROWS = ("a", "drho", "grad_rho", "ids", "work_v", "work_rho", "work_shift",
                  "work_lam", "zone", "spawn")  # fmt: skip
    ALL_ROWS = ("x", "v", "rho", "p", "mass", "work_vol", "work_prho2")

    def checkpoint(self, prefix: str = "") -> dict[str, Array]:
        """Every array (``prefix + "state." + name``) and scalar (``prefix + "scalar." +
        name``) of the state, for a checkpoint (:meth:`from_checkpoint` reads them back)."""
        data = {f"{prefix}state.{k}": v for k, v in vars(self).items() if isinstance(v, np.ndarray)}
        data.update({f"{prefix}scalar.{k}": np.array(getattr(self, k)) for k in self.SCALARS})
        return data

    def from_checkpoint(self, data: dict[str, Array], prefix: str, path: str) -> FluidState:
        """The state :meth:`checkpoint` wrote into ``data``, checked against this one (same
        shapes, dtypes and wall positions: the same case); InputError naming ``restart``."""
        arrays = {}
        ids = data.get(f"{prefix}state.ids")
        nf = self.n_fluid if ids is None else ids.shape[0]
        for name, current in vars(self).items():
            if not isinstance(current, np.ndarray):
                continue
            value = data.get(f"{prefix}state.{name}")
            shape = current.shape
            if name in self.FLUID_ROWS and shape[:1] == (self.n_fluid,):
                shape = (nf,) + shape[1:]
            elif name in self.ALL_ROWS:
                shape = (shape[0] - self.n_fluid + nf,) + shape[1:]
            if value is None or value.shape != shape or value.dtype != current.dtype:
                got = None if value is None else (value.shape, str(value.dtype))
                raise InputError(
                    "restart",
                    path,
                    f"a checkpoint of this case (state.{name}: {(shape, str(current.dtype))}"
                    f", the checkpoint has {got})",
                )
            arrays[name] = np.ascontiguousarray(value)
        missing = [k for k in self.SCALARS if f"{prefix}scalar.{k}" not in data]
        if missing:
            raise InputError("restart", path, f"a complete checkpoint (missing scalars {missing})")
        return FluidState(
            **arrays, **{k: cast(data[f"{prefix}scalar.{k}"]) for k, cast in self.SCALARS.items()}
        )

    def permute_fluid(self, order: Array) -> None:
        """Reorder the fluid rows by ``order`` (n_fluid,) (wall rows stay)."""
        nf = self.n_fluid
        for name in ("x", "v", "rho", "p", "mass"):
            arr = getattr(self, name)
            arr[:nf] = arr[:nf][order]
        for name in ("a", "drho", "ids", "zone", "spawn"):  # grad_rho is scratch
            setattr(self, name, np.ascontiguousarray(getattr(self, name)[order]))

    def resize_fluid(self, keep: Array, new: dict[str, Array]) -> None:
        """Keep the fluid rows ``keep`` (indices, in order) and append new fluid rows before
        the walls: ``new`` holds their x, v, rho, mass and zone (n_new rows; rates zero, ids
        from ``next_id``). The work arrays are reallocated (every step rewrites them)."""
        nf, dim = self.n_fluid, self.x.shape[1]
        n_new = new["x"].shape[0]
        for name in ("x", "v", "rho", "mass"):
            arr = getattr(self, name)
            setattr(self, name, np.ascontiguousarray(
                np.concatenate([arr[:nf][keep], new[name], arr[nf:]])))  # fmt: skip
        self.p = np.concatenate([self.p[:nf][keep], np.zeros(n_new), self.p[nf:]])
        self.a = np.concatenate([self.a[keep], np.zeros((n_new, dim))])
        self.drho = np.concatenate([self.drho[keep], np.zeros(n_new)])
        ids = np.arange(self.next_id, self.next_id + n_new, dtype=self.ids.dtype)
        self.next_id += n_new
        self.ids = np.concatenate([self.ids[keep], ids])
        self.zone = np.concatenate([self.zone[keep], new["zone"]]).astype(np.int8)
        self.spawn = np.concatenate([self.spawn[keep], np.zeros(n_new, np.int8)])
        nf = self.ids.shape[0]
        for name, value in self.work_arrays(nf, self.x.shape[0], dim).items():
            setattr(self, name, value)
        if self.work_shift.size:
            self.work_shift, self.work_lam = np.zeros((nf, dim)), np.zeros(nf)

    def fluid_fields(self) -> dict[str, Array]:
        """Per fluid particle, by id (the builder's order, then particles created later):
        x, v [m, m/s], rho, p, id, zone (0 the domain, k + 1 open boundary k's buffer)."""
        nf = self.n_fluid
        inv = np.argsort(self.ids, kind="stable")
        return {
            "x": self.x[:nf][inv].copy(),
            "v": self.v[:nf][inv].copy(),
            "rho": self.rho[:nf][inv].copy(),
            "p": self.p[:nf][inv].copy(),
            "id": self.ids[inv].copy(),
            "zone": self.zone[inv].copy(),
        }
