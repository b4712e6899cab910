"""The full resolved Hertz case: a rigid disk R = 2 m on a steel plate (plane strain), the
paper's five indentations d = 26-49 um, each on a plate sized to its own contact
(2a >= 20 dx, 10a deep, 20a wide), solved by dynamic relaxation. The default boundary is the
half-plane window (lagfsi.validation.hertz: the truncation boundary carries the half-plane's
field at the measured load, a few relaxations until the two agree); ``--base fixed`` runs the
plate on a fixed base instead, and compares d with a finite-element solution of that plate.

Prints, per indentation, the measured load and contact against Hertz at the measured load, the
indentation against the half-plane log formula (and the FE on a fixed base), the relaxation
rounds, iterations and wall time; then where the time goes (one relaxation step split into its
kernels). The target is under 5 minutes on 2 cores. Run:
``python benchmarks/hertz_resolved.py`` (``--across 20 --threads 2 --base half_plane``). Set
OMP_WAIT_POLICY=PASSIVE on a shared machine (lagfsi does, unless it is set).
"""

from __future__ import annotations

import argparse
import os
import time

import numba
import numpy as np

from lagfsi.solid.integrate import Relaxation
from lagfsi.validation.hertz import INDENTATIONS, build_plate, resolved_study


def breakdown(plate, steps: int = 200) -> dict[str, float]:
    """Seconds per relaxation step [s] of each part, on a built plate held at 26 um."""
    sim = plate.sim
    fe, s, m = sim.forces, sim.state, sim.model
    relax = Relaxation(m, s, fe, sim.dt, sim.free, {"disk": (0.0, -26e-6)})
    relax.step()

    def timed(fn) -> float:
        t = time.perf_counter()
        for _ in range(steps):
            fn()
        return (time.perf_counter() - t) / steps

    from lagfsi.solid.contact import contact_forces

    x = s.positions(m.X)

    def solid():
        fe.bonded_forces(s)  # gradient, stress, forces: the evaluator's own sequence

    def unlinked():
        contact_forces(
            x, m.size, m.contact_stiffness, fe.contacts.offsets, fe.contacts.indices,
            m.bond_offsets, m.bond_indices, s.f_contact,
        )  # fmt: skip

    out = {
        "relaxation step (all)": timed(relax.step),
        "forces (all)": timed(lambda: fe(s)),
        "solid (gradient, stress, forces)": timed(solid),
        "unlinked contact": timed(unlinked),
        "rigid contact (kernel + reaction)": timed(lambda: fe._rigid(s, x)),
        "residual check (every 10th step)": timed(sim._residual) / 10,
    }
    out["relaxation update (numpy)"] = out["relaxation step (all)"] - out["forces (all)"]
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--across", type=float, default=20.0, help="particles over 2a (>= 20)")
    p.add_argument("--base", choices=["half_plane", "fixed"], default="half_plane")
    p.add_argument("--threads", type=int, default=min(2, numba.config.NUMBA_NUM_THREADS))
    args = p.parse_args()
    numba.set_num_threads(args.threads)
    t0 = time.perf_counter()
    build_plate(1e-3, 4, 4).sim.solve_static(tol=1e-3)  # compile (or load) the kernels
    compile_s = time.perf_counter() - t0
    print(f"threads {args.threads}, load average {os.getloadavg()[0]:.2f}, "
          f"compile/load {compile_s:.1f} s")  # fmt: skip
    t0 = time.perf_counter()
    study = resolved_study(INDENTATIONS, across=args.across, base=args.base)
    total = time.perf_counter() - t0
    print(
        "| d [um] | particles | 2a/dx | h/a | P [MN/m] | a err | p0 err | profile RMS "
        "| d vs log | d vs FE | rounds | iterations | relax [s] | FE [s] |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in study["rows"]:
        vs_fe = f"{r['d'] / r['d_fe'] - 1:+.2%}" if "d_fe" in r else "-"
        print(
            f"| {r['d'] * 1e6:.0f} | {r['particles']} | {2 * r['a_hertz'] / r['dx']:.1f} "
            f"| {r['h'] / r['a_hertz']:.1f} | {r['P'] / 1e6:.4f} "
            f"| {r['a_fit'] / r['a_hertz'] - 1:+.2%} | {r['p_peak'] / r['p0_hertz'] - 1:+.2%} "
            f"| {r['rms_hertz']:.2%} | {r['d'] / r['d_log'] - 1:+.2%} "
            f"| {vs_fe} | {r.get('boundary_rounds', 1)} | {r['iterations']} | {r['wall_s']:.1f} "
            f"| {r.get('fe_s', 0.0):.1f} |"
        )
    relax_s = sum(r["wall_s"] for r in study["rows"])
    fe_s = sum(r.get("fe_s", 0.0) for r in study["rows"])
    print(
        f"total {total:.1f} s: build {study['build_s']:.1f} s, relaxation {relax_s:.1f} s, "
        f"FE reference {fe_s:.1f} s, measuring {total - study['build_s'] - relax_s - fe_s:.1f} s"
    )
    parts = breakdown(study["plates"][0])
    step = parts["relaxation step (all)"]
    print(f"one relaxation step on {study['rows'][0]['particles']} particles: {step * 1e3:.2f} ms")
    for name, sec in parts.items():
        print(f"  {name:36s} {sec * 1e3:7.3f} ms  {sec / step:6.1%}")
    assert all(np.isfinite(r["P"]) and r["converged"] for r in study["rows"])


if __name__ == "__main__":
    main()
