"""The cost of fracture while no bond breaks: wall time per dynamic step, same run.

The block of benchmarks/solid_throughput.py (steel in dynamic tension), 2-D and 3-D, once
with plain steel and once with a fracture energy so high that no bond breaks
(G_c = 1e12 J/m^2): the difference is the stretch test of every bond each step
(lagfsi.solid.fracture). The two are timed in turns, ``--repeats`` times, after a compile
run; prints the medians and the median of the ratios of back-to-back pairs. Target: at most
1.10. The last row is a coupled step: the paper's vessel (``vessel.toml``, water at 10 MPa in
a steel ring) refined to ``--vessel-dx``, the same two materials; with fracture on, the leak
check also looks up the crack faces at each neighbour rebuild. Run:
``python benchmarks/fracture_cost.py`` (``--n2 100000 --n3 30000 --steps 5 --repeats 30``).
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics

import numpy as np
from solid_throughput import build, time_in_turns

import lagfsi as lf
from lagfsi.case import Case
from lagfsi.validation.cases import data as builtin_case_dict

UNBREAKABLE = dataclasses.replace(lf.STEEL, fracture_energy=1e12)
VARIANTS = {"no fracture": lf.STEEL, "fracture, none breaks": UNBREAKABLE}
ORDERS = {1: lf.SolidOptions(), 2: lf.SolidOptions(order=2, horizon_dx=2.01)}


def coupled_vessel(dx: float, fracture_energy: float | None):
    """The vessel case at spacing ``dx`` [m] (its radii kept), water at 10 MPa, the steel
    given ``fracture_energy`` [J/m^2] (None: it cannot break)."""
    d = builtin_case_dict("vessel")
    d["simulation"]["dx"] = dx
    d["fluid_bodies"][0]["pressure"] = 10e6
    if fracture_energy is not None:
        d["materials"]["steel"]["fracture_energy"] = fracture_energy
    d["output"] = {"vtk": False}
    return Case.from_dict(d).build(log=None)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--n2", type=int, default=100_000)
    p.add_argument("--n3", type=int, default=30_000)
    p.add_argument("--steps", type=int, default=5)
    p.add_argument("--repeats", type=int, default=30)
    p.add_argument("--vessel-dx", type=float, default=0.0039, help="m (0.0234: the paper's)")
    args = p.parse_args()
    print(
        "| case | particles | no fracture [ms/step] | fracture on [ms/step] | ratio (median of pairs) |"
    )
    print("|---|---|---|---|---|")
    for dim, n, order in ((2, args.n2, 1), (2, args.n2, 2), (3, args.n3, 1)):
        opts = ORDERS[order]
        for mat in VARIANTS.values():
            build(100, dim, opts, mat).run(steps=2)  # compile (or load from the cache)
        sims = {k: build(n, dim, opts, m) for k, m in VARIANTS.items()}
        times = time_in_turns(sims, args.repeats, args.steps)
        broken = np.isfinite(sims["fracture, none breaks"].state.bond_broken_t).sum()
        assert broken == 0, "a bond broke: the benchmark measures the test alone"
        a, b = (times[k] for k in VARIANTS)
        med = [1e3 * statistics.median(v) for v in (a, b)]
        ratio = statistics.median(y / x for x, y in zip(a, b, strict=True))
        print(
            f"| {dim}-D block, order {order} | {sims['no fracture'].model.n} | {med[0]:.2f} | "
            f"{med[1]:.2f} | {ratio:.3f} |"
        )
    coupled_vessel(0.0234, None).run(steps=2)  # compile
    coupled_vessel(0.0234, 1e12).run(steps=2)
    sims = {k: coupled_vessel(args.vessel_dx, g) for k, g in (("off", None), ("on", 1e12))}
    times = time_in_turns(sims, args.repeats, args.steps)
    assert not sims["on"].cracked, "a bond broke: the benchmark measures the test alone"
    a, b = times["off"], times["on"]
    med = [1e3 * statistics.median(v) for v in (a, b)]
    ratio = statistics.median(y / x for x, y in zip(a, b, strict=True))
    s = sims["off"]
    print(
        f"| coupled vessel, {s.substeps} solid sub-steps | {s.fstate.n_fluid} fluid + "
        f"{s.solid.model.n} solid | {med[0]:.2f} | {med[1]:.2f} | {ratio:.3f} |"
    )


if __name__ == "__main__":
    main()
