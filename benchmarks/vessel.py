"""The paper's water-filled pressure vessel run to equilibrium (docs/validation.md §5): wall time.

Target (issue 5): under 2 minutes on 2 cores per run to equilibrium. For each plane and initial
pressure: the steps to convergence (relative change of p and u(a) below 2e-4 over 500 steps),
the wall time, the fluid and solid particle-steps per second, and the errors against §5. Run:
``python benchmarks/vessel.py`` (``--planes strain --pressures 1e7`` for one). The load average
is printed: a busy second core slows 2-thread timings.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from lagfsi.validation.vessel import ATM, build_vessel, equilibrium_reference, solve_vessel


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--planes", nargs="+", default=["strain", "stress"])
    ap.add_argument("--pressures", nargs="+", type=float, default=[ATM, 10e6])
    ap.add_argument("--method", default="wall", choices=["wall", "repulsive"])
    ap.add_argument("--layouts", nargs="+", default=["lattice", "polar"])
    args = ap.parse_args()
    build_vessel("strain", ATM).run(steps=2)  # compile (or load the on-disk cache) untimed
    print(
        "| layout | plane | p0 [Pa] | steps (solid sub-steps) | wall [s] | fluid M steps/s | "
        "p error | u error | load |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for layout, plane, p0 in (
        (lay, pl, p) for lay in args.layouts for pl in args.planes for p in args.pressures
    ):
        t0 = time.perf_counter()
        sim = build_vessel(plane, p0, args.method, layout)
        out = solve_vessel(sim)
        wall = time.perf_counter() - t0
        ref = equilibrium_reference(sim, p0, 20 * sim.fluid.dx, 25 * sim.fluid.dx)
        nf, ns = sim.fluid.n_fluid, sim.solid.model.n
        rate = nf * out["steps"] / out["wall_time_s"] / 1e6
        print(
            f"| {layout} | {plane} | {p0:.4g} | {out['steps']} ({sim.substeps} per step, {ns} solid, "
            f"{nf} fluid{'' if out['converged'] else ', NOT converged'}) | {wall:.1f} | {rate:.2f} | {out['p'] / ref['p'] - 1:+.2%} | "
            f"{out['u_inner'] / ref['u_inner'] - 1:+.2%} | {os.getloadavg()[0]:.2f} |",
            flush=True,
        )
        assert np.isfinite(out["p"])


if __name__ == "__main__":
    main()
