"""The fluid's builder: :class:`FluidBuilder` collects fluid bodies, walls, tanks, open
boundaries, gravity and periodicity and makes a :class:`~lagfsi.fluid.model.FluidModel` from
:mod:`lagfsi.core.geometry` shapes. SI units; 2-D models are per metre of depth.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable

import numpy as np

from ..core import Box, fill, neighbor_csr, neighbor_csr_periodic
from ..errors import InputError, check_positive
from .liquid import Fluid
from .model import FluidModel
from .open_boundary import make_boundary, min_layers
from .options import FluidOptions
from .walls import find_leaks

Array = np.ndarray


class FluidBuilder:
    """Collects fluid bodies, walls, gravity and periodicity; :meth:`build` makes the model.

    ``dim`` 2 or 3, ``dx`` the particle spacing [m], ``fluid`` the liquid, ``gravity`` the
    body-force acceleration (dim,) [m/s^2] (default none).
    """

    def __init__(self, dim: int, dx: float, fluid: Fluid, gravity=None) -> None:
        if dim not in (2, 3):
            raise InputError("dim", dim, "2 or 3")
        if not isinstance(fluid, Fluid):
            raise InputError("fluid", fluid, "a lagfsi Fluid")
        self.dim = dim
        self.dx = check_positive("dx", dx)
        self.fluid = fluid
        g = np.zeros(dim) if gravity is None else np.asarray(gravity, float)
        if g.shape != (dim,) or not np.all(np.isfinite(g)):
            raise InputError("gravity", gravity, f"{dim} finite numbers (m/s^2)")
        self.gravity = g
        self.fluid_parts: list[tuple[Array, ...]] = []
        self.walls: list[tuple[str, object, Array | None]] = []
        self.tanks: list[tuple[Array, Array, int | None, bool]] = []
        self.lower = np.zeros(dim)
        self.period = np.zeros(dim)
        #: (name, inflow, lower, upper, direction, velocity, pressure, non_reflecting)
        self.open: list[tuple] = []

    def add_fluid(
        self,
        shape,
        velocity=None,
        pressure: Callable | None = None,
        mass_at: str = "reference",
        mass_rate: float = 0.0,
        pump_until: float = math.inf,
    ) -> FluidBuilder:
        """Fill ``shape`` with fluid, one particle per lattice cell of side dx (see
        :meth:`add_fluid_points` for the other arguments)."""
        pts = fill(shape, self.dx)
        if pts.shape[1] != self.dim:
            raise InputError("fluid.shape", shape, f"a {self.dim}-D shape")
        return self.add_fluid_points(pts, None, velocity, pressure, mass_at, mass_rate, pump_until)

    def add_fluid_points(
        self,
        points: Array,
        volume: Array | None = None,
        velocity=None,
        pressure: Callable | None = None,
        mass_at: str = "reference",
        mass_rate: float = 0.0,
        pump_until: float = math.inf,
    ) -> FluidBuilder:
        """Fluid particles at ``points`` (n, dim) [m], about dx apart, each with its cell's
        ``volume`` (n,) [m^dim] (default dx^dim; e.g. the cells of a body-fitted, polar
        arrangement), at ``velocity`` [m/s]: (dim,) for all, or a function of the points
        ``velocity(points (n, dim)) -> (n, dim)`` for a field (default rest).

        ``pressure(points (n, dim)) -> (n,)`` [Pa], optional: the initial pressure above the
        background; the density follows from the inverse EOS (e.g. hydrostatic start).
        ``mass_at``: "reference" (default), each particle's mass is rho0 dx^dim (its cell holds
        water at the reference density; a column's weight is then rho0 g H exactly); or
        "initial", rho_init dx^dim (the cell is full of water at its initial pressure: a
        vessel filled at a gauge pressure p0 holds rho(p0) times its volume).
        ``mass_rate`` [kg/s; kg/(m s) per unit thickness in 2-D]: water pumped into these
        particles, shared in proportion to their initial masses (:func:`~.step.pump`), until
        time ``pump_until`` [s] (default: the whole run).
        """
        if mass_at not in ("reference", "initial"):
            raise InputError("fluid.mass_at", mass_at, '"reference" or "initial"')
        if not (math.isfinite(mass_rate) and mass_rate >= 0.0):
            raise InputError("fluid.mass_rate", mass_rate, "a finite rate >= 0 [kg/s]")
        if not pump_until > 0.0:
            raise InputError("fluid.pump_until", pump_until, "a time > 0 [s]")
        pts = np.asarray(points, float)
        if pts.ndim != 2 or pts.shape[1] != self.dim or not np.all(np.isfinite(pts)):
            raise InputError("fluid.points", pts.shape, f"finite points of shape (n, {self.dim})")
        cell = self.dx**self.dim
        vol = np.full(pts.shape[0], cell) if volume is None else np.asarray(volume, float)
        if vol.shape != (pts.shape[0],) or np.any(~(vol > 0.5 * cell)) or np.any(vol > 2 * cell):
            raise InputError(
                "fluid.volume", vol.shape, f"{pts.shape[0]} volumes within a factor 2 of dx^dim"
            )
        if callable(velocity):
            vel = np.asarray(velocity(pts), float)
            if vel.shape != pts.shape or not np.all(np.isfinite(vel)):
                raise InputError("fluid.velocity", "callable",
                                 f"finite velocities of shape ({pts.shape[0]}, {self.dim}) in m/s")  # fmt: skip
        else:
            vel = np.zeros(self.dim) if velocity is None else np.asarray(velocity, float)
            if vel.shape != (self.dim,) or not np.all(np.isfinite(vel)):
                raise InputError("fluid.velocity", velocity, f"{self.dim} finite numbers (m/s)")
            vel = np.tile(vel, (pts.shape[0], 1))
        if pressure is None:
            rho = np.full(pts.shape[0], self.fluid.rho0)
        else:
            p = np.asarray(pressure(pts), float)
            if p.shape != (pts.shape[0],) or not np.all(np.isfinite(p)):
                raise InputError("fluid.pressure", "callable", "finite pressures, shape (n,)")
            rho = self.fluid.density(p + self.fluid.p_background)
            if np.any(~(rho > 0)):
                raise InputError("fluid.pressure", float(p.min()), "pressures above -K")
        ref = np.full(pts.shape[0], self.fluid.rho0) if mass_at == "reference" else rho
        mass = ref * vol
        rate = mass_rate * mass / mass.sum() if mass_rate > 0 else np.zeros_like(mass)
        self.fluid_parts.append((pts, vel, rho, mass, rate, np.full(pts.shape[0], pump_until)))
        return self

    def add_inflow(self, name: str, lower, upper, direction: str, velocity) -> FluidBuilder:
        """An inflow buffer filling the box [lower, upper] [m], the flow entering the domain
        along ``direction`` ("+x", "-y", ...) through the box's downstream face, at the
        prescribed ``velocity``: (dim,) [m/s], or a function ``velocity(points (n, dim), t [s])
        -> (n, dim)`` for a profile in space and time (lagfsi.fluid.open_boundary). The box is
        a whole number of layers of dx deep, at least the kernel support 2h and half the skin.
        """
        if not callable(velocity):
            vel = np.asarray(velocity, float)
            if vel.shape != (self.dim,) or not np.all(np.isfinite(vel)):
                raise InputError(f"inflow[{name}].velocity", velocity,
                                 f"{self.dim} finite numbers (m/s) or a function (points, t)")  # fmt: skip
            velocity = lambda X, t, vel=vel: np.tile(vel, (X.shape[0], 1))  # noqa: E731
        return self._add_open(name, True, lower, upper, direction, velocity, 0.0, False)

    def add_outflow(
        self, name: str, lower, upper, direction: str, pressure: float = 0.0,
        non_reflecting: bool = False,
    ) -> FluidBuilder:  # fmt: skip
        """An outflow buffer filling the box [lower, upper] [m], the flow leaving the domain
        along ``direction`` through the box's upstream face, at the gauge ``pressure`` [Pa]
        (lagfsi.fluid.open_boundary); depth as for :meth:`add_inflow`. ``non_reflecting``:
        sound leaves instead of returning (the fluid needs an inflow then)."""
        return self._add_open(name, False, lower, upper, direction, None, pressure, non_reflecting)

    def _add_open(self, name, inflow, lower, upper, direction, velocity, pressure, non_reflecting):
        if any(o[0] == name for o in self.open):
            raise InputError("open_boundary.name", name, "a name not used by another one")
        for field_, value in (("lower", lower), ("upper", upper)):
            arr = np.asarray(value, float)
            if arr.shape != (self.dim,) or not np.all(np.isfinite(arr)):
                raise InputError(f"{'inflow' if inflow else 'outflow'}[{name}].{field_}", value,
                                 f"{self.dim} finite coordinates (m)")  # fmt: skip
        self.open.append(
            (name, inflow, lower, upper, direction, velocity, pressure, non_reflecting)
        )
        return self

    def add_wall(self, name: str, shape, velocity=None) -> FluidBuilder:
        """Fixed wall particles filling ``shape`` (as thick as the kernel support, 2h, or more);
        ``velocity`` (dim,) [m/s] the wall's own (tangential) velocity, default 0."""
        if any(w[0] == name for w in self.walls):
            raise InputError("wall.name", name, "a name not used by another wall")
        vel = None if velocity is None else np.asarray(velocity, float)
        if vel is not None and (vel.shape != (self.dim,) or not np.all(np.isfinite(vel))):
            raise InputError(f"wall[{name}].velocity", velocity, f"{self.dim} finite numbers")
        self.walls.append((name, shape, vel))
        return self

    def add_tank(self, lower, upper, layers: int | None = None, top: bool = False) -> FluidBuilder:
        """Walls around the box [lower, upper] [m] (its inner faces): a floor, side walls as high
        as the box, and a lid if ``top``; ``layers`` deep (default ceil(2 h / dx), the support).
        Periodic axes get no side walls."""
        lo, hi = np.asarray(lower, float), np.asarray(upper, float)
        Box(tuple(lo), tuple(hi))  # validates
        if lo.size != self.dim:
            raise InputError("tank.lower", lower, f"{self.dim} coordinates [m]")
        self.tanks.append((lo, hi, layers, top))
        return self

    def set_periodic(self, axis: int, lower: float, upper: float) -> FluidBuilder:
        """Make ``axis`` periodic with period upper - lower [m]."""
        if axis not in range(self.dim):
            raise InputError("periodic.axis", axis, f"an axis in 0..{self.dim - 1}")
        if not (np.isfinite(lower) and np.isfinite(upper) and upper > lower):
            raise InputError("periodic.upper", upper, f"finite and greater than lower={lower}")
        self.lower[axis] = lower
        self.period[axis] = upper - lower
        return self

    def tank_walls(self, layers_default: int) -> list[tuple[str, Box, None]]:
        """The walls (name, Box, None) of the added tanks, ``layers_default`` particle layers
        thick where a tank gives no ``layers``."""
        out = []
        for k, (lo, hi, layers, top) in enumerate(self.tanks):
            n = layers_default if layers is None else int(layers)
            if n < 1:
                raise InputError("tank.layers", layers, "an integer >= 1")
            t = n * self.dx
            tag = f"tank{k}." if len(self.tanks) > 1 else ""
            up = self.dim - 1  # the vertical axis (gravity's)
            open_ = [a for a in range(self.dim) if self.period[a] == 0 and a != up]
            ext_lo = np.array([lo[a] - (t if a in open_ else 0) for a in range(self.dim)])
            ext_hi = np.array([hi[a] + (t if a in open_ else 0) for a in range(self.dim)])
            floor_hi = ext_hi.copy()
            floor_hi[up] = lo[up]
            floor_lo = ext_lo.copy()
            floor_lo[up] = lo[up] - t
            out.append((f"{tag}bottom", Box(tuple(floor_lo), tuple(floor_hi)), None))
            if top:
                lid_lo, lid_hi = ext_lo.copy(), ext_hi.copy()
                lid_lo[up], lid_hi[up] = hi[up], hi[up] + t
                out.append((f"{tag}top", Box(tuple(lid_lo), tuple(lid_hi)), None))
            names = ("x", "y", "z")
            for a in open_:
                for side in ("min", "max"):
                    wlo, whi = ext_lo.copy(), ext_hi.copy()
                    wlo[up], whi[up] = lo[up], hi[up]
                    if side == "min":
                        whi[a] = lo[a]
                    else:
                        wlo[a] = hi[a]
                    # in 3-D the second side pair stops at the first pair's walls
                    for b in open_:
                        if b < a:
                            wlo[b], whi[b] = lo[b], hi[b]
                    out.append((f"{tag}{names[a]}{side}", Box(tuple(wlo), tuple(whi)), None))
        return out

    def build(self, options: FluidOptions | None = None, coupled: bool = False) -> FluidModel:
        """The model; ``coupled``: for a :class:`~lagfsi.fsi.CoupledSimulation` (an unset
        ``options.h_dx`` then takes the coupled default, :data:`~.options.COUPLED_H_DX`)."""
        opts = options or FluidOptions()
        if not self.fluid_parts:
            raise InputError("fluid", [], "at least one add_fluid")
        h_dx = opts.h_ratio(self.dim, coupled)
        h = h_dx * self.dx
        depth = min_layers(h_dx, opts.skin) * self.dx
        boundaries = [make_boundary(n, i, lo, hi, d, self.dx, depth, v, p, nr)
                      for n, i, lo, hi, d, v, p, nr in self.open]  # fmt: skip
        non_reflecting = [b for b in boundaries if b.non_reflecting]
        if non_reflecting and not any(b.inflow for b in boundaries):
            raise InputError(f"outflow[{non_reflecting[0].name}].non_reflecting", True,
                             "false, or an inflow in the same fluid (what the inflows bring in "
                             "is the outflow's reference)")  # fmt: skip
        parts = list(self.fluid_parts)
        zone = [np.zeros(f[0].shape[0], np.int8) for f in parts]
        for k, bd in enumerate(boundaries):
            pts = fill(bd.box, self.dx)
            vel = bd.prescribed_velocity(pts, 0.0) if bd.inflow else np.zeros_like(pts)
            rho = np.full(pts.shape[0], self.fluid.rho0)
            none = np.zeros(pts.shape[0])
            parts.append((pts, vel, rho, rho * self.dx**self.dim, none, none))
            zone.append(np.full(pts.shape[0], k + 1, np.int8))
        walls = list(self.walls) + self.tank_walls(int(math.ceil(2.0 * h_dx - 1e-9)))
        xf = np.concatenate([f[0] for f in parts])
        vf = np.concatenate([f[1] for f in parts])
        rf = np.concatenate([f[2] for f in parts])
        wx, wv, wof = [], [], []
        for k, (name, shape, vel) in enumerate(walls):
            if isinstance(shape, Box):
                _check_whole_layers(f"wall[{name}].shape", shape, self.dx)
            pts = fill(shape, self.dx)
            if pts.shape[1] != self.dim:
                raise InputError(f"wall[{name}].shape", shape, f"a {self.dim}-D shape")
            wx.append(pts)
            wv.append(np.zeros_like(pts) if vel is None else np.tile(vel, (pts.shape[0], 1)))
            wof.append(np.full(pts.shape[0], k, np.int32))
        wall_x = np.concatenate(wx) if wx else np.zeros((0, self.dim))
        wall_v = np.concatenate(wv) if wv else np.zeros((0, self.dim))
        wall_of = np.concatenate(wof) if wof else np.zeros(0, np.int32)
        per = self.period > 0
        if np.any(per):
            xf[:, per] = self.lower[per] + np.mod(xf[:, per] - self.lower[per], self.period[per])
            wall_x[:, per] = self.lower[per] + np.mod(
                wall_x[:, per] - self.lower[per], self.period[per]
            )
        self._check_overlap(np.concatenate([xf, wall_x]), xf.shape[0], [w[0] for w in walls])
        idx, which = find_leaks(xf, [w[1] for w in walls])
        if idx.size:
            raise InputError(
                "fluid",
                f"particle {int(idx[0])} at {xf[idx[0]].tolist()}",
                f"fluid outside the walls (it is inside wall {walls[which[0]][0]!r})",
            )
        nf = xf.shape[0]
        m_particle = self.fluid.rho0 * self.dx**self.dim
        c0 = self.fluid.c0
        return FluidModel(
            dim=self.dim,
            dx=self.dx,
            h=h,
            fluid=self.fluid,
            options=opts,
            n_fluid=nf,
            mass=np.concatenate(
                [
                    np.concatenate([f[3] for f in parts]),
                    np.full(wall_x.shape[0], m_particle),
                ]
            ),
            wall_x=np.ascontiguousarray(wall_x),
            wall_v=np.ascontiguousarray(wall_v),
            wall_a=np.zeros_like(wall_x),
            wall_names=[w[0] for w in walls],
            wall_shapes=[w[1] for w in walls],
            wall_of=wall_of,
            wall_volume=np.full(wall_x.shape[0], self.dx**self.dim),
            gravity=self.gravity.copy(),
            lower=self.lower.copy(),
            period=self.period.copy(),
            x_init=np.ascontiguousarray(xf),
            v_init=np.ascontiguousarray(vf),
            rho_init=rf,
            lj_D=opts.lj_strength if opts.lj_strength is not None else c0 * c0,
            lj_r0=opts.lj_r0 * self.dx,
            open_boundaries=boundaries,
            zone_init=np.concatenate(zone) if boundaries else None,
            **self._pump(parts, boundaries),
        )

    @staticmethod
    def _pump(parts: list, boundaries: list) -> dict[str, Array]:
        """Each fluid particle's pumped mass rate [kg/s] and the time its pump stops [s]
        (FluidModel.mass_rate, pump_until), none if nothing is pumped."""
        rate = np.concatenate([f[4] for f in parts])
        if not rate.any():
            return {}
        if boundaries:  # their rows come and go: a particle number no longer names one
            raise InputError("fluid.mass_rate", float(rate.sum()),
                             "0 in a run with open boundaries (inflow / outflow)")  # fmt: skip
        return {"mass_rate": rate, "pump_until": np.concatenate([f[5] for f in parts])}

    def _check_overlap(self, x: Array, nf: int, wall_names: list[str]) -> None:
        r = 0.5 * self.dx
        if np.any(self.period > 0):
            off, idx = neighbor_csr_periodic(x, r, self.lower, self.period)
        else:
            off, idx = neighbor_csr(x, r, cell=self.dx)  # a finer grid would be mostly empty
        if idx.size:
            i = int(np.repeat(np.arange(x.shape[0]), np.diff(off))[0])
            j = int(idx[0])
            what = "fluid" if i < nf else "wall"
            raise InputError(
                "particles",
                f"{what} particle at {x[i].tolist()} and another at {x[j].tolist()}",
                "fluid and walls that do not overlap (closer than dx/2)",
            )


def _check_whole_layers(field_: str, box: Box, dx: float) -> None:
    """Warn unless the thickness of a box wall (its smallest side) is a whole number of ``dx``
    [m]: the lattice starts at the box's lower corner (:func:`~lagfsi.core.fill`), so a wall
    1.5 dx thick puts a row of particles on its upper face, half a spacing closer to the fluid
    there than a wall is, which pushes the fluid off (a warning, not an error: a block whose
    upper face touches no fluid is fine)."""
    lo, hi = box.bounds()
    axis = int(np.argmin(hi - lo))
    n = (hi[axis] - lo[axis]) / dx
    if abs(n - round(n)) > 1e-6:
        off = (max(round(n), 1) - n) * dx  # how far the last row sits out of place [m]
        warnings.warn(
            f"{field_} is {hi[axis] - lo[axis]:.6g} m thick along axis {axis}, {n:.4g} dx at "
            f"dx = {dx} m: its particles at its upper face sit {off / dx:+.2f} dx out of place, "
            "and fluid there sees the wall moved; make it a whole number of dx thick",
            stacklevel=3,
        )
