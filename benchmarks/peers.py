"""lagfsi against PySPH in the same run: particle-updates per second (particles x steps / s).

    bash benchmarks/install_pysph.sh .venv-pysph
    python benchmarks/peers.py --pysph .venv-pysph [--repeats 3] [--steps 300] [--only "dam"]

Solid: PySPH's ``solid_mech.rings`` (two colliding elastic rings, Gray, Monaghan & Swift 2001:
E = 1e7 Pa, nu = 0.3975, rho = 1, dx = 0.5 mm, 17 592 particles, CubicSpline h = 1.5 dx)
against the same rings in lagfsi (two annulus bodies, plane strain, bond horizon 3 dx =
the cubic spline's support at h = 1.5 dx, approach speed 0.059 c_s each). Fluid: PySPH's
``dam_break_2d`` (WCSPH scheme: Tait, Monaghan alpha = 0.1, WendlandQuintic = Wendland C2,
h = 1.3 dx, PEC integrator, 4 boundary layers) at dx = 5 mm, with h and m reset to that dx
(peers.md: the example keeps the stock dx's h and m otherwise), against lagfsi's dam break
of the same 1 x 2 m column in a 4 x 4 m tank at the same dx (Wendland C2, h = 1.3 dx, c0 =
10 sqrt(2 g 2 m), Adami walls), twice: lagfsi with Molteni's delta-SPH (one pass) against
PySPH's default (no density diffusion, one pass), and lagfsi's default Antuono delta-SPH (the
renormalised density gradient: one more pass) against PySPH's ``--delta-sph`` (Marrone et al.
2011: the same renormalised gradient, two more passes), and once more with lagfsi's particle
shifting on (C = 8, Sun et al. 2017's delta+ shift; PySPH's WCSPH scheme has none) against
the same PySPH run. ``--only TEXT`` runs the cases whose name holds TEXT. Updates count every particle the step computes on each side: PySPH's fluid and
boundary, lagfsi's fluid (its wall rows are extrapolated, not integrated). Both sides run
alternately, each repeat; medians and their ratio are printed, with the machine load seen
before each timing (a busy second core spoils 2-thread timings).
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

import lagfsi as lf

RINGS = {"E": 1e7, "nu": 0.3975, "rho": 1.0, "dx": 0.0005, "ri": 0.03, "ro": 0.04, "spacing": 0.041}


def lagfsi_rings(steps: int) -> tuple[int, float]:
    """Build the rings, run ``steps`` steps; return (particles, wall seconds of the loop)."""
    p = RINGS
    mat = lf.ElasticSolid(E=p["E"], nu=p["nu"], rho=p["rho"], name="rubber")
    b = lf.ModelBuilder(2, p["dx"], plane="strain")
    for name, cx in (("left", -p["spacing"]), ("right", p["spacing"])):
        b.add_body(name, lf.Annulus((cx, 0.0), p["ri"], p["ro"]), mat)
    model = b.build(lf.SolidOptions(horizon_dx=3.0))
    sim = lf.Simulation(model, log=None)
    c_s = np.sqrt(mat.K / mat.rho)
    sim.state.v[:, 0] = np.where(model.X[:, 0] < 0, 1.0, -1.0) * 0.059 * c_s
    sim.run(steps=2)  # compile / load the kernels
    t0 = time.perf_counter()
    sim.run(steps=steps)
    return model.n, time.perf_counter() - t0


# PySPH 1.0b2's rings example formats 1-element arrays as scalars, which numpy >= 2.4 refuses
# (peers.md); the launcher runs the example's own source with that one print fixed.
LAUNCH = """
import importlib.util, sys
name = sys.argv.pop(1)
spec = importlib.util.find_spec(name)
src = open(spec.origin).read().replace("(pa.G, pa.E, pa.nu))", "(pa.G[0], pa.E[0], pa.nu[0]))")
src = src.replace("h=h, m=m", "h=self.h, m=self.dx**2 * ro")  # dam_break_2d: h, m at --dx
sys.argv[0] = spec.origin
exec(compile(src, spec.origin, "exec"), {"__name__": "__main__", "__file__": spec.origin})
"""


DAMBREAK_DX = 0.005  # m: PySPH's dam_break_2d column (1 x 2 m) at 80,000 fluid particles


def lagfsi_dambreak(
    steps: int, dx: float = DAMBREAK_DX, diffusion: str = "antuono", shift: float = 0.0
) -> tuple[int, float]:
    """PySPH's dam_break_2d geometry in lagfsi with delta-SPH ``diffusion`` ("antuono": with
    the renormalised density gradient, one more pass; "molteni": none) and particle shifting
    ``shift`` (0: off); return (fluid particles, loop seconds)."""
    from lagfsi.core.geometry import Box
    from lagfsi.fluid.builder import FluidBuilder
    from lagfsi.fluid.liquid import Fluid
    from lagfsi.fluid.options import FluidOptions
    from lagfsi.fluid.simulation import FluidSimulation

    g = 9.81
    fluid = Fluid(rho0=1000.0, c0=10 * np.sqrt(2 * g * 2.0))
    b = FluidBuilder(2, dx, fluid, gravity=(0.0, -g))
    b.add_fluid(Box((0.0, 0.0), (1.0, 2.0)), pressure=lambda X: 1000.0 * g * (2.0 - X[:, 1]))
    b.add_tank((0.0, 0.0), (4.0, 4.0))
    opts = FluidOptions(h_dx=1.3, diffusion=diffusion, shift=shift)
    sim = FluidSimulation(b.build(opts), log=None)
    sim.run(steps=5)  # compile / load the kernels, first neighbour lists
    t0 = time.perf_counter()
    sim.run(steps=steps)
    return sim.model.n_fluid, time.perf_counter() - t0


def pysph_run(
    venv: str, example: str, steps: int, extra: tuple[str, ...] = ()
) -> tuple[int, float]:
    """Run a PySPH example with OpenMP on 2 threads; return (particles, solver seconds)."""
    out = tempfile.mkdtemp(prefix="pysph-")
    env = dict(os.environ, OMP_NUM_THREADS="2")
    cmd = [
        os.path.join(venv, "bin", "python"),
        "-c",
        LAUNCH,
        f"pysph.examples.{example}",
        "--openmp",
        "--disable-output",
        "-d",
        out,
        "--max-steps",
        str(steps),
        *extra,
    ]
    res = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True)
    text = res.stdout + res.stderr
    took = float(re.search(r"Run took:?\s*([0-9.]+)", text).group(1))
    logtext = "".join(
        open(os.path.join(out, f)).read() for f in os.listdir(out) if f.endswith(".log")
    )
    m = re.search(r"Total:\s*(\d+)|(\d+)\s+particles|with (\d+) particles", text + logtext)
    n = int(next(g for g in m.groups() if g)) if m else 0
    return n, took


def load() -> float:
    return os.getloadavg()[0]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--pysph", required=True, help="virtual environment with pysph installed")
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--only", default="", help="run only the cases whose name holds this text")
    a = ap.parse_args()
    dam = ("--dx", str(DAMBREAK_DX))
    cases = {
        "elastic rings": (lagfsi_rings, "solid_mech.rings", ()),
        "dam break, dx = 5 mm, lagfsi Molteni delta-SPH, PySPH none (its default)": (
            lambda steps: lagfsi_dambreak(steps, diffusion="molteni"), "dam_break_2d", dam),
        "dam break, dx = 5 mm, lagfsi Antuono delta-SPH, PySPH --delta-sph (Marrone)": (
            lagfsi_dambreak, "dam_break_2d", (*dam, "--delta-sph")),
        "dam break, dx = 5 mm, lagfsi Antuono delta-SPH + shifting (C = 8), PySPH --delta-sph": (
            lambda steps: lagfsi_dambreak(steps, shift=8.0), "dam_break_2d", (*dam, "--delta-sph")),
    }  # fmt: skip
    if a.only:
        cases = {k: v for k, v in cases.items() if a.only in k}
    rows = []
    for name, (ours_fn, example, extra) in cases.items():
        pysph_run(a.pysph, example, 5, extra)  # warm-up: PySPH compiles its kernels
        ours, theirs = [], []
        for k in range(a.repeats):
            l1 = load()
            n_ours, t_ours = ours_fn(a.steps)
            l2 = load()
            n_theirs, t_theirs = pysph_run(a.pysph, example, a.steps, extra)
            ours.append(n_ours * a.steps / t_ours)
            theirs.append(n_theirs * a.steps / t_theirs)
            print(
                f"{name}, repeat {k}: lagfsi {ours[-1]:.3g} (load {l1:.2f}), PySPH "
                f"{theirs[-1]:.3g} (load {l2:.2f}) particle-updates/s; particles {n_ours} vs "
                f"{n_theirs}",
                file=sys.stderr,
                flush=True,
            )
        mo, mt = statistics.median(ours), statistics.median(theirs)
        rows.append(f"| {name}, {n_ours} vs {n_theirs} particles | {mo:.3g} | {mt:.3g} | "
                    f"{mo / mt:.2f} |")  # fmt: skip
    print("| case | lagfsi [updates/s] | PySPH [updates/s] | ratio |")
    print("|---|---|---|---|")
    print("\n".join(rows))


if __name__ == "__main__":
    main()
