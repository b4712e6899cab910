"""Static solvers side by side: Newton on a sparse tangent against dynamic relaxation.

    python benchmarks/static_solvers.py [--sizes 4 8 16 32] [--relax-up-to 8]
        [--sizes-3d 4 8 12] [--direct-up-to 8] [--repeats 3]

Case: a 2-D (plane stress) steel cantilever H = 20 mm deep, n particles across the depth,
10 H long, clamped over two layers at x = 0, a tip shear load of 1 kN per metre of thickness
(a small, linear deflection). Both solvers stop on the same residual, ||f_free|| <= 1e-10
||f_load||. Printed per size: the particle count, the median wall time of each solver over
repeats (model set-up and the JIT compile are outside the timing: a first solve at n = 2
compiles), Newton's iterations, the two tip deflections and their relative
difference, and the Timoshenko beam's tip deflection for scale (P L^3 / 3EI + P L / kGA,
k = 5/6). Dynamic relaxation grows as n^3 in wall time (n^2 particles, n iterations per
wave crossing, n crossings): it is run only up to ``--relax-up-to``.

Then the same beam in 3-D (an n x n section, 10 H long, the load spread over the tip face),
with each of Newton's linear solves forced (:mod:`lagfsi.solid.linear_solve`): the direct
factor (its 3-D fill grows fast: run up to ``--direct-up-to``) and multigrid CG, with
relaxation at the smallest size only.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import lagfsi as lf

H = 0.02  # m, beam depth
LOAD = 1e3  # N per metre of thickness
STEEL = lf.ElasticSolid(E=200e9, nu=0.3, rho=7800.0, name="steel, E = 200 GPa")


def cantilever(n: int, dim: int = 2) -> lf.Model:
    """The beam, n particles across (2-D: unit thickness; 3-D: H wide, the load LOAD H)."""
    dx = H / n
    if dim == 2:
        b = lf.ModelBuilder(2, dx, plane="stress")
        b.add_box("beam", (10 * n + 2, n), STEEL, origin=(-2 * dx, 0.0))
        traction = (0.0, -LOAD / H)
    else:
        b = lf.ModelBuilder(3, dx)
        b.add_box("beam", (10 * n + 2, n, n), STEEL, origin=(-2 * dx, 0.0, 0.0))
        traction = (0.0, -LOAD / H, 0.0)  # LOAD H in all over the H x H tip
    b.add(lf.fixed(lf.face_region("clamp", 0, "min", 2, dx), dim))
    b.add(lf.Traction(lf.face_region("tip", 0, "max", 1, dx), traction, total_area=H ** (dim - 1)))
    return b.build()


def timoshenko() -> float:
    """Tip deflection [m] of the Timoshenko cantilever, unit thickness."""
    e, nu, length = 200e9, 0.3, 10 * H
    i, a = H**3 / 12, H
    return LOAD * length**3 / (3 * e * i) + LOAD * length / (5 / 6 * e / (2 * (1 + nu)) * a)


def solve(model: lf.Model, solver: str) -> tuple[float, lf.Simulation, lf.StaticInfo]:
    sim = lf.Simulation(model, log=None)
    t0 = time.perf_counter()
    info = sim.solve_static(tol=1e-10, solver=solver, max_iter=10**8)
    wall = time.perf_counter() - t0
    if not info.converged:
        raise SystemExit(f"{solver} did not converge at N = {model.n}: {info}")
    return wall, sim, info


def tip(sim: lf.Simulation) -> float:
    return -float(sim.state.u[sim.model.regions["tip"], 1].mean())


def forced(method: str):
    """A context in which Newton's linear solves use ``method``."""
    from contextlib import contextmanager

    from lagfsi.solid import linear_solve

    @contextmanager
    def ctx():
        keep = linear_solve.DIRECT_MAX_DOFS
        linear_solve.DIRECT_MAX_DOFS = 10**12 if method == "direct" else 0
        try:
            yield
        finally:
            linear_solve.DIRECT_MAX_DOFS = keep

    return ctx()


def table_3d(sizes: list[int], direct_up_to: int, repeats: int) -> None:
    print("\n3-D cantilever (n x n section):")
    print("| n across | particles | unknowns | Newton, direct [s] | Newton, multigrid [s] "
          "| relaxation [s] | tip, multigrid [um] | direct vs multigrid |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|")
    for n in sizes:
        model = cantilever(n, 3)
        cells = {}
        for method in ("direct", "multigrid"):
            if method == "direct" and n > direct_up_to:
                continue
            with forced(method):
                runs = [solve(model, "newton") for _ in range(repeats)]
            cells[method] = (statistics.median(r[0] for r in runs), runs[0][1])
        relax = "-"
        if n == min(sizes):
            relax = (
                f"{statistics.median(solve(model, 'relaxation')[0] for _ in range(repeats)):.2f}"
            )
        mg = cells["multigrid"][1]
        direct = f"{cells['direct'][0]:.2f}" if "direct" in cells else "-"
        diff = "-"
        if "direct" in cells:
            ref = cells["direct"][1].state.u
            diff = f"{np.abs(mg.state.u - ref).max() / np.abs(ref).max():.1e}"
        print(f"| {n} | {model.n} | {int((mg.free > 0).sum())} | {direct} "
              f"| {cells['multigrid'][0]:.2f} | {relax} | {tip(mg) * 1e6:.3f} | {diff} |",
              flush=True)  # fmt: skip


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--sizes", type=int, nargs="+", default=[4, 8, 16, 32])
    p.add_argument("--relax-up-to", type=int, default=8)
    p.add_argument("--sizes-3d", type=int, nargs="*", default=[4, 8, 12])
    p.add_argument("--direct-up-to", type=int, default=8)
    p.add_argument("--repeats", type=int, default=3)
    args = p.parse_args()
    for solver in ("newton", "relaxation"):
        solve(cantilever(2), solver)  # compile (or load from the on-disk cache)
    print(f"Timoshenko tip deflection: {timoshenko() * 1e6:.3f} um")
    print("| n across | particles | Newton [s] | Newton iterations | relaxation [s] "
          "| speed-up | tip, Newton [um] | Newton vs relaxation |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|")
    for n in args.sizes:
        model = cantilever(n)
        runs = [solve(model, "newton") for _ in range(args.repeats)]
        t_newton = statistics.median(r[0] for r in runs)
        _, newton, info = runs[0]
        its = f"{info.iterations}"
        relax = speedup = diff = "-"
        if n <= args.relax_up_to:
            rruns = [solve(model, "relaxation") for _ in range(args.repeats)]
            t_relax = statistics.median(r[0] for r in rruns)
            ref = rruns[0][1]
            relax = f"{t_relax:.2f}"
            speedup = f"{t_relax / t_newton:.0f}x"
            scale = np.abs(ref.state.u).max()
            diff = f"{np.abs(newton.state.u - ref.state.u).max() / scale:.1e}"
        print(f"| {n} | {model.n} | {t_newton:.2f} | {its} | {relax} | {speedup} "
              f"| {tip(newton) * 1e6:.3f} | {diff} |", flush=True)  # fmt: skip
    if args.sizes_3d:
        with forced("multigrid"):
            solve(cantilever(2, 3), "newton")  # pyamg's first import
        table_3d(args.sizes_3d, args.direct_up_to, args.repeats)


if __name__ == "__main__":
    main()
