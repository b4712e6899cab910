"""Hertz contact (seed §4.3; docs/validation.md §3): a rigid disk pressed into a steel plate (2-D,
plane strain) and a rigid sphere pressed into a steel block (3-D).

Set-up. The plate's particles are cubes of side dx; columns sit at x = i dx, i = -n..n, so one
column is on the axis under the indenter; rows at y = (j + 1/2) dx. The undeformed top surface
is the top particles' upper cube faces, y_top = ny dx. The indenter starts touching that
surface and is held, during dynamic relaxation
(:meth:`~lagfsi.solid.simulation.Simulation.solve_static`), at the indentation d below it; each
further indentation continues from the last solution scaled by the ratio of the indentations.

Two boundaries (``base``):

- "fixed" (the paper's): the bottom row is held at zero, the sides are free.
- "half_plane" (the resolved set-up's default): the plate is a window cut from the half-plane.
  Its truncation boundary (the bottom 2 rows and the outer 2 columns on each side) carries the
  half-plane's own displacement under the Hertz pressure of the load P
  (:func:`.hertz_theory.half_plane_displacement`, Flamant superposed), referenced to zero at the
  axis particle of the bottom row, depth h. P is the model's measured load, found by repeating
  the relaxation with the boundary field of the last measured P until the two agree to 1e-4
  (a contraction: each round shrinks the mismatch ~20x; 3 rounds). The indenter's approach to
  the point at depth h is then d, so d can be compared with the half-plane's formula at that
  depth, which is what the formula describes.

Measured: the load P = the contact force on the indenter (N per metre of depth in 2-D); the
contact pressure of each particle p_i = |f_i| / (dx t) (lagfsi.solid.results.contact_pressure);
the peak pressure p0 = max p_i; the half-width a from a least-squares fit of the ellipse
p0' sqrt(1 - x^2/a^2) (a and p0' free) to the top row's p_i (a count of the particles in
contact resolves a only to +-dx/2, 5 % at 2a = 20 dx; the fit uses every particle's force).
P is the sum of the forces, measured apart from the fit, and Hertz's a, p0 are evaluated at
that P: a^2 = 4PR/(pi E*), p0 = 2P/(pi a), E* = E/(1 - nu^2). The profile error is the RMS of
p_i/p0_H - sqrt(1 - x_i^2/a_H^2) (0 outside a_H) over the top-row particles with
|x| < 1.5 a_H: Hertz's own a and p0, no fit. The indentation is compared with
d = (2P/(pi E*))[ln(2h/a) - nu/(2(1 - nu))], the half-plane's approach to the axis point at
depth h. A plate of depth h on a *fixed* base is a different elastic problem (stiffer at the
base, softer at the free sides): its d is about 7 % above the formula at h = 10 a and still
5 % above at 27 a (:mod:`.plate_fe`). So the fixed-base plate's d is compared with a
finite-element solution of the same plate under the Hertz pressure instead, which is
independent of the particle method.

3-D: F = (4/3) E* sqrt(R) d^1.5 is the approach to points far away in a half-space; the block's
fixed base at depth h is reached by the approach minus the half-space's displacement on the
axis at depth h (Boussinesq, integrated over the Hertz pressure), so the judged reference is
Hertz with that correction; the uncorrected F is reported beside it.
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from ..case import Case
from ..errors import InputError
from ..solid import STEEL, ElasticSolid, Simulation, contact_pressure
from .cases import data as builtin_case_dict
from .hertz_plot import plot_fig3
from .hertz_theory import (
    PAPER_FIGURES,
    R_PAPER,
    e_star,
    force_3d_fixed_base,
    half_plane_displacement,
    hertz_2d,
    hertz_3d,
    indentation_2d,
    load_2d,
    paper_recipe,
)
from .plate_fe import plate_indentation
from .report import CaseResult

PAPER_DX = 0.25  # m
PAPER_COUNTS = (81, 10)
INDENTATIONS = (26e-6, 30e-6, 35e-6, 40e-6, 49e-6)  # m
TOL = 1e-5  # dynamic relaxation: P within 2e-5 of its converged value (the floor is ~3e-9)
SAFETY = 0.8  # Courant number of the relaxation (the stable step includes the contact)
KAPPA = 10.0  # rigid contact penalty / cube stiffness (lagfsi.solid.rigid.RigidContact)
BASES = ("fixed", "half_plane")
TRUNCATION_LAYERS = 2  # particle layers carrying the half-plane field: a full bond family inside
LOAD_MATCH = 1e-4  # |P_measured / P_boundary - 1| at which the half-plane boundary is consistent
MAX_BOUNDARY_ROUNDS = 10  # relaxations allowed to reach LOAD_MATCH (3 are needed)


# -- the 2-D plate ------------------------------------------------------------------------------
@dataclass
class Plate:
    """A built plate with its indenter: geometry [m] and the simulation."""

    sim: Simulation
    dx: float
    nx_half: int
    ny: int
    R: float
    kappa: float
    y_top: float  # undeformed top surface
    depth: float  # from the top surface to the bottom row's centres (h)
    base: str = "fixed"  # "fixed" or "half_plane" (module docstring)

    @property
    def half_width(self) -> float:
        return (self.nx_half + 0.5) * self.dx


def build_plate(
    dx: float,
    nx_half: int,
    ny: int,
    R: float = R_PAPER,
    disk: str = "analytic",
    kappa: float = KAPPA,
    material: ElasticSolid = STEEL,
    base: str = "fixed",
) -> Plate:
    """Plate of (2 nx_half + 1) x ny particles, a rigid disk of radius R touching the top at
    x = 0: ``disk`` "analytic" or "particles" (the paper's 25 particles); ``base`` "fixed"
    (bottom row held) or "half_plane" (truncation boundary on the half-plane's field)."""
    if base not in BASES:
        raise InputError("plate.base", base, f"one of {list(BASES)}")
    y_top = ny * dx
    centre = [0.0, y_top + R]
    case = builtin_case_dict("hertz")  # cases/hertz.toml with this plate, disk and material
    case["simulation"]["dx"] = dx
    case["materials"] = {"steel": {"E": material.E, "nu": material.nu, "rho": material.rho}}
    case["bodies"][0]["shape"].update(
        counts=[2 * nx_half + 1, ny], origin=[-(nx_half + 0.5) * dx, 0.0]
    )
    rigid = case["rigid_bodies"][0]
    rigid["shape"] = (
        {"type": "disk", "centre": centre, "radius": R}
        if disk == "analytic"
        else {"type": "particles", "size": dx,
              "semicircle": {"centre": centre, "radius": R, "count": 25}}
    )  # fmt: skip
    rigid["contact"]["stiffness"] = kappa
    rigid["motion"] = {"type": "prescribed"}  # held where it is; indent() sets d
    if base == "half_plane":  # everything outside the inner box: bottom rows and side columns
        k = TRUNCATION_LAYERS
        inner = (nx_half - k + 0.5) * dx
        case["regions"] = [{"name": "truncation", "type": "box", "invert": True,
                            "lower": [-inner, k * dx], "upper": [inner, y_top + dx]}]  # fmt: skip
        case["conditions"] = [{"type": "fixed", "region": "truncation"}]  # targets: indent()
    case.pop("output", None)
    model = Case.from_dict(case).build()
    sim = Simulation(model, safety=case["simulation"]["safety"], log=None)
    return Plate(sim, dx, nx_half, ny, R, kappa, y_top, y_top - 0.5 * dx, base)


def set_half_plane_boundary(plate: Plate, P: float) -> None:
    """Put the half-plane's displacement under the Hertz pressure of load P [N/m] on the
    truncation boundary, minus its value at the axis point of the bottom row (depth h)."""
    (con,) = plate.sim.model.constraints
    X = plate.sim.model.X[con.idx]
    material = plate.sim.model.materials[0]
    u = half_plane_displacement(
        np.append(X[:, 0], 0.0), np.append(plate.y_top - X[:, 1], plate.depth), P, plate.R, material
    )
    con.target[:] = u[:-1] - u[-1]


def indent(plate: Plate, d: float, previous: float | None = None, tol: float = TOL) -> dict:
    """Hold the disk at indentation d [m] and relax; measure (see module docstring)."""
    sim = plate.sim
    m, s = sim.model, sim.state
    material = m.materials[0]
    if previous:
        s.u *= d / previous  # near-linear response: a good start
    half_plane = plate.base == "half_plane"
    P_log = load_2d(d, plate.R, material, plate.depth)  # the formula's load for this d
    P_boundary = P_log  # the half-plane boundary's load: a first guess only
    rounds, iterations, wall = 0, 0, 0.0
    while True:
        if half_plane:
            set_half_plane_boundary(plate, P_boundary)
        info = sim.solve_static(tol=tol, rigid_displacement={"disk": (0.0, -d)})
        rounds, iterations = rounds + 1, iterations + info.iterations
        wall += info.wall_time_s
        P = float(s.rb_force[0, 1])
        mismatch = P / P_boundary - 1
        if not half_plane or abs(mismatch) <= LOAD_MATCH or rounds == MAX_BOUNDARY_ROUNDS:
            break
        P_boundary = P
    Es = e_star(material)
    p = contact_pressure(m, s)
    x = m.X[:, 0] + s.u[:, 0]
    touch = p > 0
    aH, p0H = hertz_2d(P, plate.R, Es)
    out = {
        "d": d,
        "P": P,
        "p_peak": float(p.max()),
        "a_hertz": aH,
        "p0_hertz": p0H,
        "n_contact": int(touch.sum()),
        "a_count": float(np.max(np.abs(x[touch])) + 0.5 * m.dx),
        "penetration": float(np.max(np.linalg.norm(s.f_rigid, axis=1) / sim.forces.k_n[0])),
        "d_log": indentation_2d(P, plate.R, material, plate.depth),
        "P_log": P_log,
        "iterations": iterations,
        "converged": info.converged,
        "wall_s": wall,
    }
    if half_plane:
        out.update(boundary_rounds=rounds, boundary_mismatch=mismatch)
        out["converged"] &= abs(mismatch) <= LOAD_MATCH
    sample = (m.X[:, 1] > plate.y_top - m.dx) & (np.abs(x) < 1.5 * aH)
    ref = np.sqrt(np.clip(1 - x[sample] ** 2 / aH**2, 0, None))
    out["rms_hertz"] = float(np.sqrt(np.mean((p[sample] / p0H - ref) ** 2)))
    out["profile"] = (x[sample], p[sample])
    if out["n_contact"] >= 5:  # the fit needs a resolved patch

        def resid(q):
            return q[1] * np.sqrt(np.clip(1 - x[sample] ** 2 / q[0] ** 2, 0, None)) - p[sample]

        fit = least_squares(resid, [aH, p0H], x_scale=[aH, p0H])
        out["a_fit"], out["p0_fit"] = map(float, fit.x)
        out["rms_fit"] = float(np.sqrt(np.mean(fit.fun**2)) / fit.x[1])
    return out


def fe_indentation(plate: Plate, P: float, h0_per_a: float = 20.0) -> float:
    """The same plate under the Hertz pressure at load P [N/m], by finite elements."""
    material = plate.sim.model.materials[0]
    aH, p0H = hertz_2d(P, plate.R, e_star(material))
    return plate_indentation(
        plate.half_width, plate.depth, aH, p0H, material.E, material.nu, aH / h0_per_a
    )


def resolved_geometry(
    d: float,
    R: float = R_PAPER,
    across: float = 20.0,
    depth_a: float = 10.0,
    width_a: float = 10.0,
    margin: float = 1.08,
    material: ElasticSolid = STEEL,
) -> tuple[float, int, int]:
    """(dx, nx_half, ny) for indentation d [m]: ``across`` particles over 2a, a plate
    ``depth_a`` a deep and 2 ``width_a`` a wide, a from the log formula at the plate's own depth
    (solved together); dx is ``margin`` finer, as the model's a comes out a few % smaller."""
    Es = e_star(material)
    h = 0.1
    for _ in range(60):
        h = depth_a * hertz_2d(load_2d(d, R, material, h), R, Es)[0]
    a = h / depth_a
    dx = 2 * a / (across * margin)
    return dx, math.ceil(width_a * a / dx), math.ceil(h / dx + 0.5)


def resolved_study(
    ds=INDENTATIONS,
    kappa: float = KAPPA,
    fe: bool = True,
    base: str = "half_plane",
    **geometry,
) -> dict:
    """Indent a resolved plate at each d, each plate sized to its own contact (the cost of a
    relaxation grows as (plate / dx)^3: one plate fine enough for the smallest a and deep
    enough for the largest would cost 2.5 times more). ``fe``: on a fixed base, also solve the
    same plate by finite elements (``d_fe``)."""
    rows, plates, build_s = [], [], 0.0
    for d in ds:
        t0 = time.perf_counter()
        plate = build_plate(*resolved_geometry(d, **geometry), kappa=kappa, base=base)
        build_s += time.perf_counter() - t0
        row = indent(plate, d)
        if fe and base == "fixed":
            t = time.perf_counter()
            row["d_fe"] = fe_indentation(plate, row["P"])
            row["fe_s"] = time.perf_counter() - t
        row.update(
            dx=plate.dx,
            h=plate.depth,
            half_width=plate.half_width,
            particles=plate.sim.model.n,
            counts=(2 * plate.nx_half + 1, plate.ny),
        )
        rows.append(row)
        plates.append(plate)
    return {"plates": plates, "rows": rows, "build_s": build_s}


def paper_study(ds=INDENTATIONS, disk: str = "analytic", kappa: float = KAPPA) -> dict:
    """The paper's set-up: 81 x 10 particles of 0.25 m, bottom row fixed, disk R = 2 m."""
    plate = build_plate(PAPER_DX, PAPER_COUNTS[0] // 2, PAPER_COUNTS[1], disk=disk, kappa=kappa)
    rows, prev = [], None
    for d in ds:
        rows.append(indent(plate, d, prev))
        prev = d
    return {"plate": plate, "rows": rows}


def kappa_study(kappas=(1.0, 3.0, 10.0, 30.0, 100.0), d: float = 26e-6, **geometry) -> list:
    """The penalty's effect on P, a and p0 on a coarse resolved plate at one indentation (on a
    fixed base: one relaxation each; the penalty acts at the contact, whatever the base)."""
    out = []
    for k in kappas:
        row = resolved_study((d,), kappa=k, fe=False, base="fixed", **geometry)["rows"][0]
        row["kappa"] = k
        out.append(row)
    return out


# -- 3-D: a rigid sphere on a block -------------------------------------------------------------
def sphere_study(
    a_dx: float = 4.0, size_a: float = 7.0, R: float = 1.0, dx: float = 1e-3, ds_a=(1.0,)
) -> dict:
    """A sphere of radius R [m] on a block of (2n+1)^2 x nz particles (n, nz ~ size_a * a/dx),
    indented so that Hertz's a = a_dx * dx * s for each s in ``ds_a`` (d = a^2/R)."""
    a0 = a_dx * dx
    n = math.ceil(size_a * a0 / dx)
    nz = math.ceil(size_a * a0 / dx + 0.5)
    z_top = nz * dx
    case = builtin_case_dict("hertz3d")  # cases/hertz3d.toml with this study's sizes
    case["simulation"].update(dx=dx, tol=TOL, safety=SAFETY)
    case["bodies"][0]["shape"].update(
        counts=[2 * n + 1, 2 * n + 1, nz], origin=[-(n + 0.5) * dx, -(n + 0.5) * dx, 0.0]
    )
    rb = case["rigid_bodies"][0]
    rb["shape"].update(centre=[0.0, 0.0, z_top + R], radius=R)
    rb["motion"] = {"type": "prescribed"}  # solve_static below holds it at each d
    rb["contact"] = {"stiffness": KAPPA}
    case.pop("output", None)
    sim = Simulation(Case.from_dict(case).build(), safety=SAFETY, log=None)
    m, s = sim.model, sim.state
    depth = z_top - 0.5 * dx
    Es = e_star(STEEL)
    rows, prev = [], None
    for scale in ds_a:
        d = (a0 * scale) ** 2 / R
        if prev:
            s.u *= d / prev
        info = sim.solve_static(tol=TOL, rigid_displacement={"sphere": (0.0, 0.0, -d)})
        prev = d
        F = float(s.rb_force[0, 2])
        p = contact_pressure(m, s)
        r = np.linalg.norm(m.X[:, :2] + s.u[:, :2], axis=1)
        aH, _, p0H = hertz_3d(F, R, Es)
        sample = (m.X[:, 2] > z_top - dx) & (r < 1.5 * aH)

        def resid(q, r=r[sample], p=p[sample]):
            return q[1] * np.sqrt(np.clip(1 - r**2 / q[0] ** 2, 0, None)) - p

        fit = least_squares(resid, [aH, p0H], x_scale=[aH, p0H])
        rows.append(
            {
                "d": d,
                "F": F,
                "F_far": 4 / 3 * Es * math.sqrt(R) * d**1.5,
                "F_base": force_3d_fixed_base(d, R, STEEL, depth),
                "a_hertz": aH,
                "p0_hertz": p0H,
                "a_fit": float(fit.x[0]),
                "p_peak": float(p.max()),
                "n_contact": int((p > 0).sum()),
                "iterations": info.iterations,
                "wall_s": info.wall_time_s,
            }
        )
    return {"rows": rows, "n": m.n, "dx": dx, "depth": depth, "half_width": (n + 0.5) * dx, "R": R}


# -- the cases ----------------------------------------------------------------------------------
def _um(d: float) -> str:
    return f"d={d * 1e6:.0f}um"


def hertz(out_dir: str | None = None, quick: bool = False) -> CaseResult:
    """The paper's set-up beside Hertz, and the resolved set-up judged against Hertz.

    ``quick``: coarse resolved plate (2a ~ 10 dx) and two indentations, for the test suite.
    """
    t0 = time.perf_counter()
    res = CaseResult("hertz")
    Es, nu = e_star(STEEL), STEEL.nu
    ds = (26e-6, 49e-6) if quick else INDENTATIONS
    paper = paper_study(ds)
    paper_p = paper_study(ds, disk="particles")
    across = 10.0 if quick else 20.0
    resolved = resolved_study(ds, across=across)  # the half-plane window: judged
    fixed = resolved_study(ds[:1] if quick else (ds[0], ds[-1]), across=across, base="fixed")
    kap = kappa_study((1.0, 10.0, 100.0) if quick else (1.0, 3.0, 10.0, 30.0, 100.0), across=10.0)
    pp = paper["plate"]
    rr = resolved["rows"]
    res.parameters = {
        "material": {"E": STEEL.E, "nu": nu, "rho": STEEL.rho, "E_star": Es},
        "plane": "strain, thickness 1 m: loads P in N per metre",
        "R_m": R_PAPER,
        "indentations_m": list(ds),
        "kappa_r": KAPPA,
        "static_solver": "relaxation (Newton, measured 2.5x slower on this contact case)",
        "paper_setup": {"dx_m": PAPER_DX, "counts": list(PAPER_COUNTS), "h_m": pp.depth},
        "resolved_setup": {
            "boundary": "half-plane window: the bottom 2 rows and outer 2 columns carry the "
            "half-plane's displacement under the Hertz pressure at the measured P (Flamant)",
            "dx_m": [r["dx"] for r in rr],
            "counts": [list(r["counts"]) for r in rr],
            "particles": [r["particles"] for r in rr],
            "h_m": [r["h"] for r in rr],
            "h_over_a": [r["h"] / r["a_hertz"] for r in rr],
            "width_over_a": [2 * r["half_width"] / r["a_hertz"] for r in rr],
            "2a_over_dx": [2 * r["a_hertz"] / r["dx"] for r in rr],
            "iterations": [r["iterations"] for r in rr],
            "boundary_rounds": [r["boundary_rounds"] for r in rr],
            "boundary_load_mismatch": [r["boundary_mismatch"] for r in rr],
        },
        "fixed_base_setup": {
            "boundary": "bottom row fixed, sides free",
            "counts": [list(r["counts"]) for r in fixed["rows"]],
            "h_over_a": [r["h"] / r["a_hertz"] for r in fixed["rows"]],
        },
        "paper_figures": {
            _um(d): {"P_kN": v[0] / 1e3, "p0_GPa": v[1] / 1e9} for d, v in PAPER_FIGURES.items()
        },
    }
    for row, rowp in zip(paper["rows"], paper_p["rows"], strict=True):
        d, P, tag = row["d"], row["P"], f"paper_setup.{_um(row['d'])}"
        res.add(f"{tag}.P", P, row["P_log"], None,
                f"model load [N/m] vs Hertz's P for this d (log formula, h = {pp.depth} m); "
                f"{row['n_contact']} particle(s) in contact")  # fmt: skip
        res.add(f"{tag}.p0", row["p_peak"], row["p0_hertz"], None,
                "model peak pressure (one particle: P / dx) vs Hertz p0 at the model's P")  # fmt: skip
        res.add(f"{tag}.a", row["a_count"], row["a_hertz"], None,
                "model half-width (half the particle in contact, dx/2) vs Hertz a at the model's "
                "P: the patch is far smaller than one particle")  # fmt: skip
        res.add(f"{tag}.particle_disk.P", rowp["P"], P, None,
                "the paper's 25-particle disk vs the analytic disk (same single particle loaded)")  # fmt: skip
        res.add(f"{tag}.penetration_d", row["penetration"] / d, 0.0, None,
                f"penalty penetration / d (kappa_r = {KAPPA:g}; one particle takes the load)")  # fmt: skip
        a_geo, p_recipe = paper_recipe(d, R_PAPER, Es)
        res.add(f"paper.{_um(d)}.a_geometric", a_geo, PAPER_DX, None,
                "the paper's a = R sin(acos((R-d)/R)) [m] vs one particle dx = 0.25 m")  # fmt: skip
        if d in PAPER_FIGURES:
            Pp, p0p = PAPER_FIGURES[d]
            res.add(f"paper.{_um(d)}.P", Pp, row["P_log"], None,
                    "the paper's load (printed as kN) vs Hertz's P [N/m] for this d and h")  # fmt: skip
            res.add(f"paper.{_um(d)}.p0", p0p, p_recipe, None,
                    "the paper's peak stress vs its own recipe a E'/(2R) (4 pi times smaller)")  # fmt: skip
            res.add(f"paper.{_um(d)}.p0_vs_hertz", p0p, hertz_2d(row["P_log"], R_PAPER, Es)[1], None,
                    "the paper's peak stress vs Hertz p0 for this d and h")  # fmt: skip
    tol = 0.05
    for row in resolved["rows"]:
        tag = f"resolved.{_um(row['d'])}"
        res.add(f"{tag}.p0", row["p_peak"], row["p0_hertz"], tol,
                "peak particle pressure vs Hertz p0 = 2P/(pi a) at the measured P")  # fmt: skip
        res.add(f"{tag}.a", row["a_fit"], row["a_hertz"], tol,
                "half-width of the fitted ellipse vs Hertz a = sqrt(4PR/(pi E*)) at the measured P")  # fmt: skip
        res.add(f"{tag}.profile_rms", row["rms_hertz"], 0.0, tol,
                "RMS of p/p0_H - sqrt(1 - x^2/a_H^2) over |x| < 1.5 a_H (Hertz's a, p0; no fit)")  # fmt: skip
        res.add(f"{tag}.d_vs_log", row["d"], row["d_log"], tol,
                f"imposed d vs the half-plane log formula at h = {row['h']:.4g} m (the bottom "
                "row, where the window's boundary field is referenced to zero)")  # fmt: skip
        res.add(f"{tag}.P_vs_log", row["P"], row["P_log"], None, "load vs the log formula's P(d)")
        res.add(f"{tag}.p0_fit", row["p0_fit"], row["p0_hertz"], None, "fitted ellipse's p0")
        res.add(f"{tag}.fit_rms", row["rms_fit"], 0.0, None, "RMS residual of the ellipse fit / p0")
        res.add(f"{tag}.penetration_dx", row["penetration"] / row["dx"], 0.0, None,
                "largest penalty penetration / dx")  # fmt: skip
    for row in fixed["rows"]:
        tag = f"fixed_base.{_um(row['d'])}"
        res.add(f"{tag}.d_vs_fe", row["d"], row["d_fe"], tol,
                "plate on a fixed base (free sides): imposed d vs a finite-element solution of "
                "the same plate under the Hertz pressure at the measured P")  # fmt: skip
        res.add(f"{tag}.d_vs_log", row["d"], row["d_log"], None,
                f"the same plate vs the half-plane formula at h = {row['h']:.4g} m: the formula "
                "is not a fixed-base plate's (about 7 % at h = 10 a)")  # fmt: skip
        res.add(f"{tag}.p0", row["p_peak"], row["p0_hertz"], None,
                "peak pressure vs Hertz p0 at the measured P (local: the base hardly matters)")  # fmt: skip
    stiff = kap[-1]
    for row in kap:
        tag = f"kappa={row['kappa']:g}"
        for q in ("P", "a_fit", "p_peak"):
            res.add(f"{tag}.{q}", row[q], stiff[q], None,
                    f"coarse plate (2a ~ 10 dx), d = 26 um: vs kappa = {stiff['kappa']:g}")  # fmt: skip
        res.add(f"{tag}.penetration_d", row["penetration"] / row["d"], 0.0, None,
                "largest penetration / d")  # fmt: skip
    if out_dir is not None:
        res.figures.append(
            plot_fig3(paper, paper_p, resolved, os.path.join(out_dir, "hertz_fig3.png"))
        )
    res.wall_time_s = time.perf_counter() - t0
    return res


def hertz3d(out_dir: str | None = None, quick: bool = False) -> CaseResult:
    """A rigid sphere on a block, coarser than the 2-D case: F(d) against Hertz."""
    t0 = time.perf_counter()
    res = CaseResult("hertz3d")
    study = (
        sphere_study(a_dx=3.0, size_a=5.0, ds_a=(1.0,)) if quick else sphere_study(ds_a=(1.0, 1.25))
    )
    res.parameters = {k: study[k] for k in ("n", "dx", "depth", "half_width", "R")}
    res.parameters["iterations"] = [r["iterations"] for r in study["rows"]]
    res.parameters["kappa_r"] = KAPPA
    res.parameters["static_solver"] = "relaxation (the tangent of 94k particles would not fit)"
    res.parameters["a_over_dx"] = [r["a_hertz"] / study["dx"] for r in study["rows"]]
    res.parameters["depth_over_a"] = [study["depth"] / r["a_hertz"] for r in study["rows"]]
    for row in study["rows"]:
        tag = _um(row["d"])
        res.add(f"{tag}.F", row["F"], row["F_base"], 0.10,
                "load vs Hertz with the half-space's axis displacement at the fixed base "
                "(Boussinesq) taken off the approach")  # fmt: skip
        res.add(f"{tag}.F_far", row["F"], row["F_far"], None,
                "load vs (4/3) E* sqrt(R) d^1.5 (the approach to points far away)")  # fmt: skip
        res.add(f"{tag}.a", row["a_fit"], row["a_hertz"], None,
                f"fitted contact radius vs Hertz a at the measured F ({row['a_hertz'] / study['dx']:.1f} dx)")  # fmt: skip
        res.add(
            f"{tag}.p0", row["p_peak"], row["p0_hertz"], None, "peak particle pressure vs Hertz p0"
        )
    res.wall_time_s = time.perf_counter() - t0
    return res
