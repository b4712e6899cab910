"""Throughput of the WCSPH fluid: the 2-D dam break (a x 2a column in a 4a tank).

Prints particle-updates per second (fluid particles x steps / wall second), the median over
repeats, with the JIT compile (or cache load) time reported apart, for N of about 10k and 100k
fluid particles. Run: ``python benchmarks/fluid_dambreak.py`` (``--sizes 10000 100000
--steps 50 --repeats 5 --threads 2``). Set OMP_WAIT_POLICY=PASSIVE on a shared machine: numba's
OpenMP threads otherwise spin while another process holds a core.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import time

import numba
import numpy as np

from lagfsi.core.geometry import Box
from lagfsi.fluid.builder import FluidBuilder
from lagfsi.fluid.liquid import Fluid
from lagfsi.fluid.options import FluidOptions
from lagfsi.fluid.simulation import FluidSimulation

G = 9.81


def build(n_fluid: int, options: FluidOptions) -> FluidSimulation:
    """Dam break with about ``n_fluid`` fluid particles (n x 2n column), a = 1 m."""
    n = max(4, round(math.sqrt(n_fluid / 2)))
    a = 1.0
    dx = a / n
    fluid = Fluid(rho0=1000.0, c0=10 * math.sqrt(2 * G * 2 * a))
    b = FluidBuilder(2, dx, fluid, gravity=(0.0, -G))
    b.add_fluid(Box((0.0, 0.0), (a, 2 * a)), pressure=lambda X: 1000.0 * G * (2 * a - X[:, 1]))
    b.add_tank((0.0, 0.0), (4 * a, 3 * a))
    return FluidSimulation(b.build(options), log=None)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--sizes", type=int, nargs="+", default=[10_000, 100_000])
    p.add_argument("--steps", type=int, default=50)
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--threads", type=int, default=numba.config.NUMBA_NUM_THREADS)
    p.add_argument("--kernel", default="wendland_c2")
    p.add_argument("--h-dx", type=float, default=1.5)
    p.add_argument("--diffusion", default="antuono", choices=["antuono", "molteni"])
    args = p.parse_args()
    numba.set_num_threads(args.threads)
    opts = FluidOptions(kernel=args.kernel, h_dx=args.h_dx, diffusion=args.diffusion)
    t0 = time.perf_counter()
    build(200, opts).run(steps=3)  # compile (or load from the on-disk cache)
    print(f"compile/load of kernels: {time.perf_counter() - t0:.2f} s")
    print(
        f"threads {args.threads}, kernel {args.kernel}, h = {args.h_dx} dx, "
        f"delta-SPH {args.diffusion}, "
        f"OMP_WAIT_POLICY={os.environ.get('OMP_WAIT_POLICY', 'unset')}, "
        f"load average {os.getloadavg()[0]:.2f}"
    )
    print(
        "| fluid particles | all particles | steps | median wall [s] | particle-steps/s | rebuilds |"
    )
    print("|---|---|---|---|---|---|")
    for n in args.sizes:
        sim = build(n, opts)
        sim.run(steps=5)  # first rebuilds, warm caches
        times = []
        r0 = sim.nlist.rebuilds
        for _ in range(args.repeats):
            t = time.perf_counter()
            sim.run(steps=args.steps)
            times.append(time.perf_counter() - t)
        med = statistics.median(times)
        nf = sim.model.n_fluid
        print(
            f"| {nf} | {sim.model.n} | {args.steps} | {med:.3f} | {nf * args.steps / med:.3g} | "
            f"{sim.nlist.rebuilds - r0} |"
        )
        assert np.all(np.isfinite(sim.state.x))


if __name__ == "__main__":
    main()
