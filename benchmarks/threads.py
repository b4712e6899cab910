"""One numba thread against all of them, by problem size: the WCSPH dam break of
benchmarks/fluid_dambreak.py at several sizes, the wall time per step on 1 thread and on
numba.config.NUMBA_NUM_THREADS, timed in turns (``--repeats`` pairs after a warm-up), medians.
Each parallel loop wakes the other threads; on a small problem that can cost more than they
save (the reason the tests run on one thread, tests/conftest.py). Run:
``python benchmarks/threads.py`` (``--sizes 1000 4000 16000 64000 --repeats 3``).
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numba
from fluid_dambreak import build

from lagfsi.fluid.options import FluidOptions


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--sizes", type=int, nargs="+", default=[1000, 4000, 16000, 64000])
    p.add_argument("--repeats", type=int, default=3)
    args = p.parse_args()
    many = numba.config.NUMBA_NUM_THREADS
    opts = FluidOptions()
    build(200, opts).run(steps=3)  # compile (or load from the on-disk cache)
    print(f"1 against {many} threads, OMP_WAIT_POLICY={os.environ.get('OMP_WAIT_POLICY')}, "
          f"load average {os.getloadavg()[0]:.2f}")  # fmt: skip
    print(f"| fluid particles | 1 thread [ms/step] | {many} threads [ms/step] | ratio |")
    print("|---|---|---|---|")
    for n in args.sizes:
        sim = build(n, opts)
        sim.run(steps=5)
        steps = max(10, int(2e5 / n))  # about the same work per timing
        times: dict[int, list[float]] = {1: [], many: []}
        for _ in range(args.repeats):
            for threads in (1, many):
                numba.set_num_threads(threads)
                t = time.perf_counter()
                sim.run(steps=steps)
                times[threads].append((time.perf_counter() - t) / steps)
        one, all_ = statistics.median(times[1]), statistics.median(times[many])
        print(f"| {sim.model.n_fluid} | {one * 1e3:.2f} | {all_ * 1e3:.2f} | {all_ / one:.2f} |")
    numba.set_num_threads(many)


if __name__ == "__main__":
    main()
