"""The paper's Hertz study through a Dask sweep: five indentations for each of six disk radii.

Seed §4.3: "this close match was repeated for ... small disk radii ranging from 2-5 inches as
well as 20 to 50 meter". Here the paper's set-up (``cases/hertz.toml``: 81 x 10 steel particles
of 0.25 m, bottom row fixed) is swept over R in {2 in, 3.5 in, 5 in, 2 m, 20 m, 50 m} and
d in {26, 30, 35, 40, 49} um with :func:`lagfsi.run.sweep.sweep` (issue 9). Each row compares the
model's load P with the 2-D Hertz load at that d from the log formula (docs/validation.md §3, depth
of the fixed row), and with the paper's own recipe P = pi a p0 / 2, a = R sin(acos((R-d)/R)),
p0 = a E*/(2R). All rows are informative: with 0.25 m particles one particle carries the whole
load (the contact patch is millimetres wide), so this set-up cannot resolve Hertz at any R;
the study shows how the unresolved model and the two formulas part with R.
"""

from __future__ import annotations

import math
import os
import shutil
import tempfile
import time

from ..run import run_sweep as sweep
from ..solid import STEEL
from .cases import CASES_DIR
from .hertz_theory import e_star, load_2d, paper_recipe
from .report import CaseResult

RADII = (0.0508, 0.0889, 0.127, 2.0, 20.0, 50.0)  # m: 2, 3.5, 5 in; 2, 20, 50 m
INDENTATIONS = (26e-6, 30e-6, 35e-6, 40e-6, 49e-6)  # m
PLATE_TOP = 2.5  # m: 10 particles of 0.25 m
FIXED_DEPTH = 2.375  # m: from the top surface to the centres of the fixed row


def hertz_study(out_dir: str | None = None, workers: int = 2) -> CaseResult:
    """Sweep R x d on the paper's plate; P against Hertz's log formula and the paper's recipe."""
    t0 = time.perf_counter()
    folder = (
        os.path.join(out_dir, "hertz_study") if out_dir else tempfile.mkdtemp(prefix="hertz-study-")
    )
    rows = [
        {"rigid_bodies.0.shape.radius": R, "rigid_bodies.0.shape.centre.1": PLATE_TOP + R}
        for R in RADII
    ]
    settings = {"rigid_bodies.0.motion.displacement.1": [-d for d in INDENTATIONS]}
    shutil.rmtree(folder, ignore_errors=True)  # the study's own folder: computed afresh
    results = sweep(str(CASES_DIR / "hertz.toml"), settings, rows, folder, workers=workers)
    res = CaseResult("hertz_study")
    res.parameters = {
        "radii_m": list(RADII),
        "indentations_m": list(INDENTATIONS),
        "case": "cases/hertz.toml",
        "sweep_table": os.path.join(folder, "results.csv"),
        "runs": len(results),
        "failed": sum(r["status"] == "failed" for r in results),
    }
    Es = e_star(STEEL)
    curves: dict[float, list[tuple[float, float, float, float]]] = {}
    for r in results:
        R = r["rigid_bodies.0.shape.radius"]
        d = -r["rigid_bodies.0.motion.displacement.1"]
        if r["status"] != "converged":
            res.add(f"R={R:g}.d={d * 1e6:g}um.P", math.nan, math.nan, None, f"run {r['status']}")
            continue
        P = r["rigid_disk_force_y_N"]
        P_log = load_2d(d, R, STEEL, FIXED_DEPTH)
        a_geo, p_recipe = paper_recipe(d, R, Es)
        P_recipe = math.pi * a_geo * p_recipe / 2
        res.add(
            f"R={R:g}.d={d * 1e6:g}um.P",
            P,
            P_log,
            None,
            "model load [N/m] against Hertz's log formula at the fixed row's depth",
        )
        res.add(
            f"R={R:g}.d={d * 1e6:g}um.P_paper_recipe",
            P_recipe,
            P_log,
            None,
            "the paper's recipe pi a p0 / 2 against the log formula",
        )
        curves.setdefault(R, []).append((d, P, P_log, P_recipe))
    res.wall_time_s = time.perf_counter() - t0
    if out_dir is not None:
        res.figures.append(_plot(curves, os.path.join(out_dir, "hertz_study.png")))
    return res


def _plot(curves, path: str) -> str:
    from .plots import plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for k, (R, pts) in enumerate(sorted(curves.items())):
        pts.sort()
        d = [p[0] * 1e6 for p in pts]
        colour = f"C{k}"
        ax.plot(d, [p[1] for p in pts], "o-", color=colour, label=f"model, R = {R:g} m")
        ax.plot(
            d, [p[2] for p in pts], "--", color=colour, label=f"Hertz (log formula), R = {R:g} m"
        )
    ax.set_yscale("log")
    ax.set_xlabel("indentation d [um]")
    ax.set_ylabel("load P [N/m]")
    ax.set_title("paper's set-up (0.25 m particles): model load vs Hertz, six radii", fontsize=10)
    ax.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
