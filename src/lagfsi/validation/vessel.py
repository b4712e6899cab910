"""The paper's water-filled pressure vessel (seed §4.4; docs/validation.md §4, §5): a steel ring five
particles thick around a water disk of radius 20 particles, dx = 0.0234 m, water K = 2.15 GPa
at an initial gauge pressure p0, no gravity, nothing outside.

Two particle layouts (:func:`~.lame.vessel_points`): "lattice", the paper's square lattice cut
by the circles, and "polar", body-fitted concentric layers whose cells sum exactly to the disk
and the ring. The lattice ring is a staircase body: a finite-element model of its cells is
itself ~11 % more compliant than Lamé's circular ring (its corner teeth carry almost no hoop
load; tests/test_lame.py), so the lattice vessel cannot meet Lamé's u(a) at 5 particles; the
polar ring meets it to 1 %. The polar water is *packed* before the run
(:func:`lagfsi.fluid.packing.pack_fluid_points`, the ring held, equal volumes pi a^2 / n): circles
of particles are not a rest state of the SPH momentum equation (the kernel-gradient moment
|g| h ~ 0.06), and at 1 atm with the real K the flow that residual drives makes the pressure
creep 22 % low; packed to |g| h <= 2e-4 the vessel holds 1 atm to 0.4 %. The lattice water is
already at rest (a full lattice with the ring's cells) and is not packed.

(i) The paper's run (lattice): 1000 coupled (fluid) steps, undamped, from rest; the radial
movement of solid and liquid particles against time is plotted like the paper's Fig. 7, and
the run must be stable (finite, no leak, kinetic energy not growing).
(ii) To equilibrium with a drag (:func:`solve_vessel`): the final mean water pressure and the
ring's radial displacement against the exact coupled equilibrium of docs/validation.md §5
(:func:`~.lame.vessel_equilibrium`), both layouts, plane strain and stress, 1 atm and 10 MPa.
The water starts at p0 with density rho(p0) and the mass of its cell at that density (the
vessel is *filled* at p0: mass_at="initial"). The displacement measured is the mean radial
displacement of the ring particles facing the water, against Lamé's u at each one's radius
under the reference pressure (Lamé u falls about 1 % per dx/2 there).
(iii) The ring alone under a prescribed pressure (:func:`~.lame.vessel_ring`).

Both couplings of :mod:`lagfsi.fsi.coupling` run at the same set-up: "wall" (judged; the default)
and the paper's "repulsive" (reported: it cannot hold the pressure, see the notes).
"""

from __future__ import annotations

import math
import os
import time

import numpy as np

from ..core import Disk
from ..fluid import WATER, FluidBuilder, FluidOptions, pack_fluid_points
from ..fsi import CoupledSimulation, CouplingOptions
from ..solid import STEEL, ElasticSolid, SolidOptions
from .lame import (
    PAPER_DX,
    PAPER_N_INNER,
    PAPER_N_WALL,
    lame,
    paper_vessel,
    ring_builder,
    vessel_points,
)
from .lame import vessel_equilibrium as vessel_reference
from .report import CaseResult

Array = np.ndarray
ATM = 101_325.0  # Pa (the paper writes 101,135)
#: Drag [1/s] of the runs to equilibrium: about a tenth of the coupled breathing frequency
#: (~9e3 rad/s), so the breathing and the acoustic modes decay within a few periods (the
#: lattice vessel converges in 3000-3500 steps; 1000 and 5000 1/s give the same equilibrium
#: to 3e-5; a light drag of 300 1/s had not settled after 12,000 steps).
EQUILIBRIUM_DRAG = 1000.0
#: Packing tolerance, max |g| h, of the polar water (1264 particles: ~1900 iterations, ~5 s).
PACKING_TOL = 2e-4


def build_vessel(
    plane: str = "strain",
    p0: float = ATM,
    method: str = "wall",
    layout: str = "lattice",
    dx: float = PAPER_DX,
    n_inner: int = PAPER_N_INNER,
    n_wall: int = PAPER_N_WALL,
    solid_options: SolidOptions | None = None,
    pack: bool | None = None,
    log=None,
    material: ElasticSolid = STEEL,
    guard: bool = False,
    mass_rate: float = 0.0,
    pump_until: float = math.inf,
) -> CoupledSimulation:
    """The coupled vessel (module docstring): water at gauge pressure ``p0`` [Pa] inside the
    ring of ``material`` (the paper's steel), plane ``strain`` or ``stress``, coupling
    ``method``, particles on the square ``layout`` "lattice" (the paper's) or on concentric
    circles, "polar" (body-fitted); the disk r <= b is the container the water must stay in
    (a leak check). ``pack``: pack the water against the ring first (default: for the polar
    layout). ``guard``: the fluid's wall guard on the ring's particles too (violent flow at a
    crack's mouth; CouplingOptions.guard_solid). ``mass_rate`` [kg/(m s)], ``pump_until``
    [s]: water pumped in (:meth:`~lagfsi.fluid.FluidBuilder.add_fluid_points`)."""
    _, ring = paper_vessel(dx, n_inner, n_wall)
    pts = vessel_points(layout, dx, n_inner, n_wall)
    builder = ring_builder(plane, dx, n_inner, n_wall, material=material, layout=layout)
    solid = builder.build(solid_options)
    water_x, water_volume = pts["water_x"], pts["water_volume"]
    options = FluidOptions(wall="adami" if method == "wall" else "lennard_jones")
    if layout == "polar" if pack is None else pack:
        water_x, water_volume = pack_water(pts, dx, n_inner * dx, options)
    fb = FluidBuilder(2, dx, WATER)
    fb.add_fluid_points(
        water_x, water_volume, pressure=lambda x: np.full(len(x), p0), mass_at="initial",
        mass_rate=mass_rate, pump_until=pump_until,
    )  # fmt: skip
    fluid = fb.build(options, coupled=True)  # no fixed walls: the ring is the only wall
    options = CouplingOptions(
        method=method, container=Disk(ring.centre, ring.outer), guard_solid=guard
    )
    return CoupledSimulation(solid, fluid, options, log=log)


def pack_water(
    pts: dict[str, Array], dx: float, a: float, options: FluidOptions
) -> tuple[Array, Array]:
    """The water particles of ``pts`` (:func:`~.lame.vessel_points`) packed against the ring
    (held), with equal volumes summing to pi a^2 [m^2]: (points (n, 2) [m], volumes (n,))."""
    n = pts["water_x"].shape[0]
    volume = np.full(n, math.pi * a * a / n)
    packed = pack_fluid_points(
        pts["water_x"], volume, dx, pts["ring_x"], pts["ring_volume"],
        h_dx=options.h_ratio(2, coupled=True), kernel=options.kernel, tol=PACKING_TOL,
    )  # fmt: skip
    if not packed.converged:
        raise RuntimeError(
            f"vessel water packing stalled at |g| h = {packed.residual:.2g} after "
            f"{packed.iterations} iterations (tolerance {PACKING_TOL:g})"
        )
    return packed.points, volume


def ring_radial(sim: CoupledSimulation) -> tuple[Array, Array, Array]:
    """(r (n,) reference radius [m], u_r (n,) radial displacement [m], inner (k,) indices of
    the particles facing the water) of the vessel's ring."""
    m = sim.solid.model
    r = np.hypot(m.X[:, 0], m.X[:, 1])
    u_r = np.sum(sim.solid.state.u * m.X, axis=1) / r
    return r, u_r, m.region("inner")


def solve_vessel(
    sim: CoupledSimulation,
    drag: float = EQUILIBRIUM_DRAG,
    chunk: int = 500,
    tol: float = 2e-4,
    max_steps: int = 12_000,
) -> dict:
    """Run the vessel with a drag until the mean pressure and the inner-surface displacement
    change by less than ``tol`` (relative) over ``chunk`` steps; returns p [Pa], u_inner [m],
    steps, converged, the last relative changes and the wall time [s]."""
    start = time.perf_counter()
    nf = sim.fluid.n_fluid
    _, u_r, inner = ring_radial(sim)
    last = (float(np.mean(sim.fstate.p[:nf])), 0.0)
    steps, converged, dp, du = 0, False, math.inf, math.inf
    while steps < max_steps:
        sim.run(steps=chunk, damping=drag)
        steps += chunk
        _, u_r, _ = ring_radial(sim)
        now = (float(np.mean(sim.fstate.p[:nf])), float(np.mean(u_r[inner])))
        # relative changes; a pressure that has fallen to ~0 (the repulsive coupling) counts as
        # converged when it changes by less than tol times 1 Pa
        dp = abs(now[0] - last[0]) / max(abs(now[0]), 1.0)
        du = abs(now[1] - last[1]) / max(abs(now[1]), 1e-15)
        last = now
        if dp < tol and du < tol:
            converged = True
            break
    return {
        "p": last[0],
        "u_inner": last[1],
        "steps": steps,
        "converged": converged,
        "dp": dp,
        "du": du,
        "wall_time_s": time.perf_counter() - start,
    }


def equilibrium_reference(sim: CoupledSimulation, p0: float, a: float, b: float) -> dict:
    """§5's coupled equilibrium of this vessel (ring a..b [m], water at gauge ``p0`` [Pa]):
    p [Pa], u(a) [m], and the mean Lamé u at the inner-surface particles' radii under that p."""
    m = sim.solid.model
    mat = m.materials[0]
    p, u_a = vessel_reference(a, b, p0, sim.fluid.fluid.K, mat.E, mat.nu, m.plane)
    r, _, inner = ring_radial(sim)
    u_inner = float(np.mean(lame(r[inner], a, b, p, mat.E, mat.nu, m.plane)["u"]))
    return {"p": p, "u_a": u_a, "u_inner": u_inner}


def paper_run(
    plane: str = "strain", p0: float = ATM, steps: int = 1000, every: int = 5, **build
) -> dict:
    """The paper's run (i): ``steps`` undamped coupled steps from rest. Returns the time series
    t [s] and the mean radial displacement [m] of the ring's inner and outer surface particles
    and of the water particles in three bands of initial radius (centre, middle, edge), the
    kinetic energy [J/m] and the simulation."""
    sim = build_vessel(plane, p0, **build)
    r_s, _, inner = ring_radial(sim)
    outer = sim.solid.model.region("outer")
    x0 = sim.fluid.x_init
    r0 = np.hypot(x0[:, 0], x0[:, 1])
    a = float(np.max(r0))
    bands = {"water r < a/3": r0 < a / 3, "water a/3..2a/3": (r0 >= a / 3) & (r0 < 2 * a / 3),
             "water edge": r0 >= 2 * a / 3}  # fmt: skip
    rows: list[list[float]] = []

    def record(s: CoupledSimulation) -> None:
        _, u_r, _ = ring_radial(s)
        f = s.fluid_fields()
        dr = np.hypot(f["x"][:, 0], f["x"][:, 1]) - r0
        rows.append([s.t, float(np.mean(u_r[inner])), float(np.mean(u_r[outer])),
                     *[float(np.mean(dr[m])) for m in bands.values()], s.kinetic_energy()])  # fmt: skip

    record(sim)
    sim.run(steps=steps, callback=record, every=every)
    data = np.asarray(rows)
    return {"t": data[:, 0], "ring_inner": data[:, 1], "ring_outer": data[:, 2],
            "water": {k: data[:, 3 + i] for i, k in enumerate(bands)}, "ke": data[:, -1],
            "sim": sim}  # fmt: skip


def plot_fig7(run: dict, u_static: float, path: str) -> str:
    """The paper's Fig. 7: radial movement of (a) the steel and (b) the water particles
    against time, with the static Lamé-coupled u(a) for scale."""
    from .plots import plt, save_figure

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
    t = run["t"] * 1e3
    ax1.plot(t, run["ring_inner"] * 1e6, label="ring, inner surface")
    ax1.plot(t, run["ring_outer"] * 1e6, label="ring, outer surface")
    ax1.axhline(u_static * 1e6, color="k", ls="--", lw=1, label="coupled equilibrium u(a)")
    for k, v in run["water"].items():
        ax2.plot(t, v * 1e6, label=k)
    for ax, title in ((ax1, "(a) steel particles"), (ax2, "(b) water particles")):
        ax.set_xlabel("t [ms]")
        ax.set_ylabel("mean radial displacement [µm]")
        ax.set_title(title, fontsize=10)
        ax.legend(fontsize=8)
    return save_figure(fig, path)


LAYOUTS = ("lattice", "polar")
#: Targets of issue 5 (ii): relative error of p and u(a) at 10 MPa and at 1 atm.
TOLERANCE = {10e6: 0.02, ATM: 0.05}


def vessel(out_dir: str | None = None, quick: bool = False) -> CaseResult:
    """The vessel case (module docstring): (i) the paper's run, (ii) equilibria (plane strain
    and stress at 1 atm and 10 MPa, "wall" coupling judged, "repulsive" reported at plane
    strain), (iii) the ring alone. ``quick``: (ii) only at plane strain (for tests)."""
    from .lame import vessel_ring

    start = time.perf_counter()
    res = CaseResult("vessel")
    dx, n_in, n_w = PAPER_DX, PAPER_N_INNER, PAPER_N_WALL
    a, b = n_in * dx, (n_in + n_w) * dx
    res.parameters = {"dx_m": dx, "a_m": a, "b_m": b, "water_K_Pa": WATER.K,
                      "drag_per_s": EQUILIBRIUM_DRAG, "solid": "steel, correspondence (default)"}  # fmt: skip
    # (i) the paper's run
    run = paper_run("strain", ATM)
    ref = equilibrium_reference(run["sim"], ATM, a, b)
    ke = run["ke"]
    half = len(ke) // 2
    growth = float(np.max(ke[half:]) / np.max(ke[:half]))
    res.add("paper_run.ke_growth", growth, 1.0, 0.5,
            f"max kinetic energy over the second half of 1000 undamped steps ({run['t'][-1] * 1e3:.2f}"
            " ms; the paper's 1000 steps of 147 ns are 0.15 ms) over the first half's: a stable "
            "undamped run (no leak, finite values: checked by the run) keeps it near 1")  # fmt: skip
    res.add("paper_run.ring_inner_mean_u", float(np.mean(run["ring_inner"][len(ke) // 2 :])),
            ref["u_inner"], None, "mean over the second half of the undamped run (oscillates "
            "about the equilibrium: a suddenly applied pressure overshoots to ~2x)")  # fmt: skip
    if out_dir is not None:
        res.figures.append(plot_fig7(run, ref["u_a"], os.path.join(out_dir, "vessel_fig7.png")))
    # (ii) equilibria
    planes = ("strain",) if quick else ("strain", "stress")
    runs = [("wall", layout, plane) for layout in LAYOUTS for plane in planes]
    runs.append(("repulsive", "lattice", "strain"))
    for method, layout, plane in runs:
        for p0, tag in ((ATM, "1atm"), (10e6, "10MPa")):
            sim = build_vessel(plane, p0, method, layout)
            out = solve_vessel(sim)
            ref = equilibrium_reference(sim, p0, a, b)
            # judged: the default coupling on the body-fitted vessel; the paper's lattice layout
            # and the paper's repulsive coupling are shown beside it (the project's rule for
            # the paper's own approaches, as for its Hertz set-up and its pair springs)
            judged = method == "wall" and layout == "polar"
            tol = TOLERANCE[p0] if judged else None
            key = f"{method}.{layout}.{plane}.{tag}"
            state = "converged" if out["converged"] else "NOT converged"
            paper = "lattice" if method == "wall" else "coupling"
            why = "" if judged else f" [the paper's {paper}: shown, target not applied]"
            res.add(f"{key}.p", out["p"], ref["p"], tol,
                    f"mean water pressure; {state} in {out['steps']} steps "
                    f"({out['wall_time_s']:.1f} s); docs/validation.md §5{why}")  # fmt: skip
            stair = (" — the staircase ring is itself ~11 % softer than Lamé's circle (FE, "
                     "tests/test_lame.py)") if layout == "lattice" and method == "wall" else ""  # fmt: skip
            res.add(f"{key}.u_inner", out["u_inner"], ref["u_inner"], tol,
                    f"ring particles facing the water vs Lamé u at their radii under the "
                    f"reference p (u(a) = {ref['u_a']:.5g} m){why}{stair}")  # fmt: skip
    # the polar water as laid out, not packed: why the packing is there (info)
    if not quick:
        sim = build_vessel("strain", ATM, "wall", "polar", pack=False)
        out = solve_vessel(sim)
        ref = equilibrium_reference(sim, ATM, a, b)
        state = "converged" if out["converged"] else "NOT converged"
        res.add("wall.polar_unpacked.strain.1atm.p", out["p"], ref["p"], None,
                f"the polar water on its circles, not packed; {state} in {out['steps']} steps: "
                "the layout's residual flow makes the pressure creep")  # fmt: skip
        res.add("wall.polar_unpacked.strain.1atm.u_inner", out["u_inner"], ref["u_inner"], None,
                "the same run's inner-surface displacement vs Lamé")  # fmt: skip
    # (iii) the ring alone
    for plane in ("strain",) if quick else ("strain", "stress"):
        ring = vessel_ring(plane)
        for name, q in ring.quantities.items():
            res.quantities[f"ring_alone.{plane}.{name}"] = q
    res.wall_time_s = time.perf_counter() - start
    return res
