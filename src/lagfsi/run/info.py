"""``lagfsi info``: what a case will do, before anything runs."""

from __future__ import annotations

import numpy as np

from ..case import Case
from ..solid import DEFAULT_SAFETY, check_dt
from .estimate import available_memory, case_size

#: Measured throughput of the bonded solid, particle-updates per second on 2 cores
#: (benchmarks/solid_throughput.py, 3-D, 10k particles: 1.27e6). Used for the estimate only.
SOLID_UPDATES_PER_S = 1.0e6
#: Measured WCSPH throughput on 2 cores (benchmarks/fluid_dambreak.py, 2-D dam break, 100k
#: fluid particles: 1.37e6 particle-steps/s). Used for the estimate only.
FLUID_UPDATES_PER_S = 1.3e6
#: Bytes per particle of the State's arrays, per (dim) component: u, v, a and three force
#: arrays are (N, dim); H, P, A are (N, dim, dim).
STATE_VECTORS, STATE_TENSORS = 7, 3


#: Particles above which ``lagfsi info`` describes a case from its tables alone (no build).
BUILD_LIMIT = 2_000_000


def describe_case(case: Case) -> str:
    """Particle counts, time step, run-time and memory estimates, and the chosen methods. A
    case of more than :data:`BUILD_LIMIT` particles is described from its tables, unbuilt."""
    size = case_size(case)
    avail = available_memory()
    memory = (
        f"estimated peak memory of a run: {size.bytes / 2**30:.3g} GiB"
        + (f" ({avail / 2**30:.3g} GiB available)" if avail is not None else "")
        + ("; it does not fit: a run is refused" if avail is not None and size.bytes > avail
           else "")
    )  # fmt: skip
    if size.particles > BUILD_LIMIT:
        return describe_unbuilt(case, size, memory)
    if case.physics == "fluid":
        return describe_fluid_case(case) + "\n" + memory
    if case.physics == "fsi":
        return describe_fsi_case(case) + "\n" + memory
    return describe_solid_case(case) + "\n" + memory


def describe_unbuilt(case: Case, size, memory: str) -> str:
    """A large case from its tables: counts, the acoustic time step, steps, run time, memory."""
    s = case.spec.simulation
    counts = ", ".join(f"{v:,} {k}" for k, v in size.counts.items())
    lines = [f"case: {case.name}",
             f"{size.particles:,} particles ({counts}), estimated from the tables without "
             f"building them ({s.dim}-D, dx = {s.dx:g} m)"]  # fmt: skip
    if "solid" in size.counts:
        c_p = max(m.p_wave_speed(getattr(s, "plane", "strain") if s.dim == 2 else "3d")
                  for m in case.spec.materials.values())  # fmt: skip
        dt = DEFAULT_SAFETY * s.dx / c_p if getattr(s, "dt", None) is None else s.dt
        lines.append(f"solid: c_P = {c_p:.1f} m/s, stable dt about {dt:.4g} s (without rigid "
                     "contact; the run computes it exactly)")  # fmt: skip
    if "fluid" in size.counts:
        o, q = case.spec.fluid, case.spec.liquid
        h = o.h_ratio(s.dim, coupled=case.physics == "fsi") * s.dx
        lines.append(f"fluid: c0 = {q.c0:.4g} m/s, acoustic step {o.cfl * h / q.c0:.4g} s at rest")
    rate = SOLID_UPDATES_PER_S if case.physics == "solid" else FLUID_UPDATES_PER_S
    steps = getattr(s, "steps", None)
    if steps is not None:
        lines.append(f"run: {steps} steps; estimated run time {size.particles * steps / rate:.3g} s "
                     f"at {rate:.2g} particle-updates/s")  # fmt: skip
    lines.append(memory)
    return "\n".join(lines)


def describe_solid_case(case: Case) -> str:
    """A solid case, built: counts, conditions, the time step, run-time and memory estimates."""
    model = case.build()
    s = case.spec.simulation
    d = model.dim
    c_p = max(m.p_wave_speed(model.plane) for m in model.materials)
    dt = check_dt(model, s.dt, s.safety)  # the run's own check: a dt it refuses is refused here
    model_bytes = sum(v.nbytes for v in vars(model).values() if isinstance(v, np.ndarray))
    state_bytes = model.n * 8 * (STATE_VECTORS * d + STATE_TENSORS * d * d)
    total = model_bytes + state_bytes
    lines = [f"case: {case.name}", model.describe()]
    for k, name in enumerate(model.body_names):
        mat = model.materials[k]
        lines.append(
            f"  body {name!r}: {int(np.sum(model.body_of == k))} particles of {mat.name} "
            f"(E = {mat.E:.4g} Pa, nu = {mat.nu:g}, rho = {mat.rho:g} kg/m^3)"
        )
    for c in model.constraints:
        where = "at the particles" if c.mirror is None else "at the face (ghosts)"
        lines.append(f"  condition: {c.kind} on {c.name!r} ({c.idx.size} particles, {where})")
    for load in model.loads:
        lines.append(f"  load on {load.name!r}: total {load.force.sum(axis=0).tolist()} N")
    lines.append(f"time step: c_P = {c_p:.1f} m/s, dt = {dt:.4g} s (Courant {s.safety:g})")
    if s.mode == "dynamic":
        steps = s.steps if s.steps is not None else int(np.ceil((s.end_time or 0.0) / dt))
        lines.append(f"dynamic run: {steps} steps to t = {steps * dt:.4g} s")
    else:
        # dynamic relaxation needs O(a few wave transits) of the longest body dimension
        span = np.ptp(model.X, axis=0).max() / model.dx + 1
        steps = int(60 * span)
        lines.append(
            f"static solve: dynamic relaxation to tol = {s.tol:g}, about {steps} iterations "
            f"(at most {s.max_iter})"
        )
    lines.append(
        f"estimated run time: {model.n * steps / SOLID_UPDATES_PER_S:.3g} s "
        f"(at {SOLID_UPDATES_PER_S:.2g} particle-updates/s), plus kernel compile on first use"
    )
    lines.append(
        f"estimated memory: {total / 2**20:.3g} MiB ({total / model.n:.0f} B per particle)"
    )
    o = case.spec.output
    lines.append(
        f"output: VTK {'every ' + str(o.every) + ' steps' if o.every else 'final state'}"
        f"{', checkpoints every ' + str(o.checkpoint_every) + ' steps' if o.checkpoint_every else ''}"
    )
    return "\n".join(lines)


def describe_fluid_case(case) -> str:
    """A fluid case: particle counts, the initial time-step limits, step count and memory
    estimates, the methods. The rates of the initial state are evaluated once (for the force
    limit), which compiles the fluid kernels on first use."""
    from ..fluid import FluidSimulation, time_step_limits

    model = case.build()
    s, o = case.spec.simulation, case.spec.output
    sim = FluidSimulation(model, dt=s.dt, log=None)
    lim = time_step_limits(model, sim.state)
    st = sim.state
    state_bytes = sum(v.nbytes for v in vars(st).values() if isinstance(v, np.ndarray))
    total = state_bytes + sim.nlist.indices.nbytes + sim.nlist.offsets.nbytes
    lines = [f"case: {case.name}", model.describe()]
    for k, name in enumerate(model.wall_names):
        lines.append(f"  wall {name!r}: {int(np.sum(model.wall_of == k))} particles")
    lines.append(
        f"  gravity {model.gravity.tolist()} m/s^2, fluid mass {sim.fluid_mass():.6g} kg"
        + (" per m of depth" if model.dim == 2 else "")
    )
    lines.append(
        "time step limits: acoustic {acoustic:.4g} s, viscous {viscous:.4g} s, force {force:.4g} s"
        " -> dt = {dt:.4g} s".format(**lim)
        + (" (adaptive)" if s.dt is None else f"; fixed dt = {s.dt:.4g} s")
    )
    if s.steps is not None:
        steps = s.steps
        lines.append(f"run: {s.steps} steps")
    else:
        steps = int(np.ceil(s.end_time / sim.dt0))
        lines.append(
            f"run: to t = {s.end_time:.6g} s, about {steps} steps "
            "at the initial dt (adaptive steps shrink as the flow speeds up)"
        )
    lines.append(
        f"estimated run time: {model.n * steps / FLUID_UPDATES_PER_S:.3g} s "
        f"(at {FLUID_UPDATES_PER_S:.2g} particle-steps/s), plus kernel compile on first use"
    )
    if s.damping > 0:
        lines.append(f"settling drag {s.damping:g} 1/s until t = {s.damping_time:.6g} s")
    lines.append(
        f"estimated memory: {total / 2**20:.3g} MiB ({total / model.n:.0f} B per particle, "
        f"neighbour list of {sim.nlist.indices.size} entries)"
    )
    cadence = (
        f"every {o.every} steps" if o.every
        else f"every {o.every_time:g} s" if o.every_time else "first and final state"
    )  # fmt: skip
    lines.append(f"output: VTK {cadence}" + (" (with wall particles)" if o.walls else ""))
    return "\n".join(lines)


#: Python overhead of one solid sub-step in a coupled run [s] (the kick/drift glue; measured on
#: the vessel, whose 712-particle ring makes it dominant). Used for the estimate only.
FSI_SUBSTEP_OVERHEAD_S = 1.0e-4


def describe_fsi_case(case) -> str:
    """Counts, both time steps, the coupling and a run-time estimate of a coupled case."""
    lines = [f"case: {case.name}"]
    sim = case.build(log=lines.append)
    steps = case.steps(sim.dt)
    nf, ns = sim.fluid.n_fluid, sim.solid.model.n
    o = sim.options
    lines.append(
        f"coupled run: {steps} fluid steps to t = {steps * sim.dt:.4g} s, {steps * sim.substeps} "
        f"solid steps; coupling {o.method} (wall acceleration {o.wall_acceleration}); leak "
        f"checks: solid cubes{', container' if o.container is not None else ''}"
    )
    # one fluid step: the fluid rows at the WCSPH rate, then k solid sub-steps
    per_step = sim.fluid.n / FLUID_UPDATES_PER_S + sim.substeps * (
        ns / SOLID_UPDATES_PER_S + FSI_SUBSTEP_OVERHEAD_S
    )
    lines.append(
        f"estimated run time: {steps * per_step:.3g} s ({nf} fluid + {sim.fluid.n - nf} wall "
        f"rows at {FLUID_UPDATES_PER_S:.2g} particle-steps/s, {ns} solid particles x "
        f"{sim.substeps} sub-steps at {SOLID_UPDATES_PER_S:.2g}/s + {FSI_SUBSTEP_OVERHEAD_S:g} s "
        "each), plus kernel compile on first use"
    )
    lines.append("outputs: solid.pvd, fluid.pvd, series.csv, checkpoint.npz, run.log, summary.json")
    return "\n".join(lines)
