"""The benchmark table: particle-updates per second and peak memory per particle.

    python benchmarks/run.py [--quick] [--repeats 3]

Cases: (a) a bonded steel block in dynamic tension (base fixed, top pulled at 0.01 m/s), 3-D
and 2-D; (b) the 2-D WCSPH dam break (a x 2a column in a 4a x 3a tank, Adami walls, Antuono
delta-SPH, h = 1.5 dx); (c) the FSI pressure vessel (the paper's steel ring 5 particles
thick around water at 1 atm, K = 2.15 GPa, lattice layout, scaled up by its water radius;
one coupled step is one fluid step and its solid sub-steps, and its updates count fluid and
solid particles once per coupled step). Sizes: 10k, 100k and 1M particles in 2-D, 100k in
3-D (``--quick``: 10k and 100k only). Each size runs in a fresh
subprocess so that its peak resident memory is its own: memory per particle is
(peak RSS - RSS after imports) / N. The JIT compile (or on-disk cache load) time is measured
apart, on a tiny model, before the timed steps. Medians over repeats; the machine's load
average is printed beside each row because a busy second core spoils 2-thread timings.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys

WORKER = r"""
import json, resource, statistics, sys, time
import numpy as np
import lagfsi as lf

def rss_kb():
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmRSS"):
                return int(line.split()[1])

kind, n_target, steps, repeats = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])

def solid(n, dim):
    side = max(4, round(n ** (1 / dim)))
    dx = 0.01
    b = lf.ModelBuilder(dim, dx)
    b.add_box("block", (side,) * dim, lf.STEEL)
    b.add(lf.fixed(lf.face_region("base", 1, "min", 2, dx), dim))
    v = [None] * dim
    v[1] = 0.01
    b.add(lf.Velocity(lf.face_region("top", 1, "max", 2, dx), tuple(v)))
    return lf.Simulation(b.build(), log=None)

def dambreak(n):
    import math
    from lagfsi.fluid import Fluid, FluidOptions
    from lagfsi.fluid import FluidBuilder, FluidSimulation
    from lagfsi.core import Box
    k = max(4, round(math.sqrt(n / 2)))
    dx, g = 1.0 / k, 9.81
    b = FluidBuilder(2, dx, Fluid(rho0=1000.0, c0=10 * math.sqrt(2 * g * 2.0)), gravity=(0.0, -g))
    b.add_fluid(Box((0.0, 0.0), (1.0, 2.0)), pressure=lambda X: 1000.0 * g * (2.0 - X[:, 1]))
    b.add_tank((0.0, 0.0), (4.0, 3.0))
    return FluidSimulation(b.build(FluidOptions()), log=None)

def vessel(n):
    import math
    from lagfsi.validation.vessel import ATM, build_vessel
    n_inner = max(6, round(math.sqrt(n / math.pi)))  # water ~ pi n_inner^2 particles
    return build_vessel("strain", ATM, "wall", "lattice", dx=0.0234, n_inner=n_inner, n_wall=5)

def count(sim):
    if kind == "fluid2d":
        return sim.model.n_fluid
    if kind == "fsi2d":
        return sim.fluid.n_fluid + sim.solid.model.n
    return sim.model.n

build = {"solid3d": lambda n: solid(n, 3), "solid2d": lambda n: solid(n, 2),
         "fluid2d": dambreak, "fsi2d": vessel}[kind]
t0 = time.perf_counter()
build(200).run(steps=2)
compile_s = time.perf_counter() - t0
base = rss_kb()
sim = build(n_target)
sim.run(steps=2)  # first neighbour lists and work arrays: part of the peak, not of the timing
times = []
for _ in range(repeats):
    t = time.perf_counter()
    sim.run(steps=steps)
    times.append(time.perf_counter() - t)
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
med = statistics.median(times)
n = count(sim)
print(json.dumps({"kind": kind, "n": n, "steps": steps, "median_s": med,
                  "updates_per_s": n * steps / med, "compile_s": compile_s,
                  "bytes_per_particle": (peak - base) * 1024 / n}))
"""


def run(kind: str, n: int, steps: int, repeats: int) -> dict:
    load = os.getloadavg()[0]
    out = subprocess.run(
        [sys.executable, "-c", WORKER, kind, str(n), str(steps), str(repeats)],
        capture_output=True,
        text=True,
        check=True,
    )
    row = json.loads(out.stdout.strip().splitlines()[-1])
    row["load"] = load
    return row


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    sizes2d = [10_000, 100_000] if a.quick else [10_000, 100_000, 1_000_000]
    plan = [("solid3d", 100_000, 20)] + [
        (kind, n, 20 if n < 1_000_000 else 5)
        for kind in ("solid2d", "fluid2d", "fsi2d")
        for n in sizes2d
    ]
    print(
        "| case | particles | steps | median [s] | particle-updates/s | bytes/particle | compile [s] | load |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for kind, n, steps in plan:
        r = run(kind, n, steps, a.repeats)
        print(
            f"| {kind} | {r['n']} | {steps} | {r['median_s']:.3f} | {r['updates_per_s']:.3g} | "
            f"{r['bytes_per_particle']:.0f} | {r['compile_s']:.2f} | {r['load']:.2f} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
