"""Turek & Hron's FSI1: the elastic flag behind the cylinder in a steady channel flow at Re = 20
(docs/validation.md §11; ``cases/turek_hron_fsi1.toml``).

Reference (S. Turek, J. Hron, "Proposal for numerical benchmarking of fluid-structure
interaction between an elastic object and laminar incompressible flow", in H.-J. Bungartz,
M. Schäfer (eds.), *Fluid-Structure Interaction*, Lecture Notes in Computational Science and
Engineering 53, Springer 2006, 371–385, table of FSI1): point A, the flag's free end at
(0.6, 0.2) m, moves u_x = 0.0227 mm, u_y = 0.8209 mm; the fluid's force on cylinder and flag
together is a drag of 14.295 N/m and a lift of 0.7638 N/m.

The force on the cylinder is the reaction of its wall particles' terms in the fluid's momentum
equation, the flag's the interface force on its particles
(:meth:`~lagfsi.fsi.CoupledSimulation.wall_forces`); point A's displacement is extended from
the two particles of the flag's last column next to it (:func:`~.turek_hron.point_a`). All are
means over a window once the flow has settled: SPH forces carry particle noise.
"""

from __future__ import annotations

import os
import time

import numpy as np

from ..case import Case
from .cases import data as builtin_case_dict
from .report import CaseResult
from .turek_hron import POINT_A, point_a

#: Turek & Hron 2006, FSI1: point A [m], drag and lift on cylinder + flag [N/m].
FSI1 = {"ux": 0.0227e-3, "uy": 0.8209e-3, "drag": 14.295, "lift": 0.7638}


def fsi1_run(t_end: float | None = None, window: tuple[float, float] = (6.0, 8.0),
             sample_dt: float = 0.02) -> dict:  # fmt: skip
    """Run the case file to the end of ``window`` [s] (or ``t_end``), sampling point A's
    displacement and the force on cylinder + flag every ``sample_dt`` [s] inside it."""
    d = builtin_case_dict("turek_hron_fsi1")
    if t_end is not None:
        d["simulation"]["end_time"] = t_end
        window = (min(window[0], 0.5 * t_end), t_end)
    case = Case.from_dict(d)
    sim = case.build(log=None)
    near = np.argsort(np.linalg.norm(sim.solid.model.X - POINT_A, axis=1))[:2]
    t0 = time.perf_counter()
    times, disp, force = [], [], []
    dt = sim.dt
    sim.run(steps=max(round(window[0] / dt), 0))
    for t in np.arange(window[0] + sample_dt, window[1] + 0.5 * sample_dt, sample_dt):
        sim.run(steps=max(round(t / dt) - sim.step, 0))
        f = sim.wall_forces()
        force.append(f["cylinder"] + f["solid"])
        disp.append(point_a(sim.solid, near))
        times.append(sim.t)
    fs = sim.fstate
    m = float(np.sum(fs.mass[: fs.n_fluid][fs.zone == 0]))
    return {
        "t": np.array(times), "disp": np.array(disp), "force": np.array(force),
        "steps": sim.step, "substeps": sim.substeps, "wall_s": time.perf_counter() - t0,
        "n_fluid": fs.n_fluid, "n_solid": sim.solid.model.n, "domain_mass": m,
        "across": 4, "dx": case.spec.simulation.dx,
    }  # fmt: skip


def turek_hron_fsi1(out_dir: str | None = None) -> CaseResult:
    """FSI1 (module docstring): drag within 5 %, u_y(A) within 10 %; u_x(A) and the lift
    reported; with ``out_dir`` the history (turek_hron_fsi1.png)."""
    t0 = time.perf_counter()
    r = fsi1_run()
    res = CaseResult("turek_hron_fsi1")
    res.parameters = {
        "dx": r["dx"], "particles_across_flag": r["across"], "fluid_rows_at_end": r["n_fluid"],
        "solid_particles": r["n_solid"], "window_s": [6.0, 8.0], "steps": r["steps"],
        "solid_substeps": r["substeps"], "run_s": r["wall_s"],
    }  # fmt: skip
    w = "mean over t = 6-8 s"
    res.add("drag", r["force"][:, 0].mean(), FSI1["drag"], 0.05,
            f"force on cylinder + flag along x [N/m], {w}")  # fmt: skip
    res.add("lift", r["force"][:, 1].mean(), FSI1["lift"], None, f"along y [N/m], {w}")
    res.add("u_y(A)", r["disp"][:, 1].mean(), FSI1["uy"], 0.10, f"point A's u_y [m], {w}")
    res.add("u_x(A)", r["disp"][:, 0].mean(), FSI1["ux"], None, f"point A's u_x [m], {w}")
    if out_dir is not None:
        from .plots import plt, save_figure

        fig, (ax, bx) = plt.subplots(1, 2, figsize=(9.0, 3.6))
        ax.plot(r["t"], r["force"][:, 0], lw=0.8, label="drag")
        ax.plot(r["t"], r["force"][:, 1], lw=0.8, label="lift")
        ax.axhline(FSI1["drag"], color="C0", ls=":", lw=1)
        ax.axhline(FSI1["lift"], color="C1", ls=":", lw=1)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("force on cylinder + flag [N/m]")
        ax.legend(fontsize=8)
        bx.plot(r["t"], 1e3 * r["disp"][:, 1], lw=0.8, label="u_y(A)")
        bx.plot(r["t"], 1e3 * r["disp"][:, 0], lw=0.8, label="u_x(A)")
        bx.axhline(1e3 * FSI1["uy"], color="C0", ls=":", lw=1)
        bx.axhline(1e3 * FSI1["ux"], color="C1", ls=":", lw=1)
        bx.set_xlabel("t [s]")
        bx.set_ylabel("point A [mm]")
        bx.legend(fontsize=8)
        fig.suptitle("Turek & Hron FSI1 (dotted: reference), 4 particles across the flag",
                     fontsize=9)  # fmt: skip
        res.figures.append(save_figure(fig, os.path.join(out_dir, "turek_hron_fsi1.png")))
    res.wall_time_s = time.perf_counter() - t0
    return res
