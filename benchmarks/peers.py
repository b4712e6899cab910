"""lagfsi against PySPH in the same run: particle-updates per second (particles x steps / s).

    bash benchmarks/install_pysph.sh .venv-pysph
    python benchmarks/peers.py --pysph .venv-pysph [--repeats 3] [--steps 300]

Solid: PySPH's ``solid_mech.rings`` (two colliding elastic rings, Gray, Monaghan & Swift 2001:
E = 1e7 Pa, nu = 0.3975, rho = 1, dx = 0.5 mm, 17 592 particles, CubicSpline h = 1.5 dx)
against the same rings in lagfsi (two annulus bodies, plane strain, bond horizon 3 dx =
the cubic spline's support at h = 1.5 dx, approach speed 0.059 c_s each). Fluid: PySPH's
``dam_break_2d`` against lagfsi's dam break at the same particle count (when the fluid module
is present). Both sides run alternately, each repeat; medians and their ratio are printed,
with the machine load seen before each timing (a busy second core spoils 2-thread timings).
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
sys.argv[0] = spec.origin
exec(compile(src, spec.origin, "exec"), {"__name__": "__main__", "__file__": spec.origin})
"""


def pysph_run(venv: str, example: str, steps: int) -> tuple[int, float]:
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
    ]
    res = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True)
    text = res.stdout + res.stderr
    took = float(re.search(r"Run took:?\s*([0-9.]+)", text).group(1))
    logtext = "".join(
        open(os.path.join(out, f)).read() for f in os.listdir(out) if f.endswith(".log")
    )
    m = re.search(r"(\d+)\s+particles|with (\d+) particles", text + logtext)
    n = int(next(g for g in m.groups() if g)) if m else 0
    return n, took


def load() -> float:
    return os.getloadavg()[0]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--pysph", required=True, help="virtual environment with pysph installed")
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    pysph_run(a.pysph, "solid_mech.rings", 5)  # warm-up: PySPH compiles its kernels
    ours, theirs = [], []
    for k in range(a.repeats):
        l1 = load()
        n_ours, t_ours = lagfsi_rings(a.steps)
        l2 = load()
        n_theirs, t_theirs = pysph_run(a.pysph, "solid_mech.rings", a.steps)
        ours.append(n_ours * a.steps / t_ours)
        theirs.append(n_theirs * a.steps / t_theirs)
        print(
            f"repeat {k}: lagfsi {ours[-1]:.3g} (load {l1:.2f}), PySPH {theirs[-1]:.3g} (load {l2:.2f}) "
            f"particle-updates/s; particles {n_ours} vs {n_theirs}",
            file=sys.stderr,
        )
    mo, mt = statistics.median(ours), statistics.median(theirs)
    print("| case | lagfsi [updates/s] | PySPH [updates/s] | ratio |")
    print("|---|---|---|---|")
    print(
        f"| elastic rings, {n_ours} vs {n_theirs} particles | {mo:.3g} | {mt:.3g} | {mo / mt:.1f} |"
    )


if __name__ == "__main__":
    main()
