"""The paper's bar in tension, compression (seed §4.1) and the block in shear (§4.2).

References (docs/validation.md §1–2): uniaxial stress sigma = E eps, eps = dL/L; reaction E eps A;
lateral contraction from the paper's eq. 12, dd = -d (1 - (1 + dL/L)^(-nu)), inverted for
nu_eff = -ln(1 + dd/d) / ln(1 + dL/L); shear tau = G gamma, gamma = delta / H.

Geometry: the paper's 5 x 11 x 5 cubes of dx = 0.0234 m, L = 11 dx = 0.2574 m between the end
faces, elongation 0.8566 um of that length. The grips carry the homogeneous field
u_y = eps (Y - L/2) at their particle centres.

*Roller* ends prescribe only u_y, *clamped* ends also hold u_x = u_z = 0. A bond family
reaches ``reach`` layers, so a grip must be 2*reach layers thick for the free particles next to
it to see full families there (peridynamic practice: conditions are applied over a layer as
deep as the horizon, e.g. Macek & Silling 2007). With such grips the roller bar's exact
solution is homogeneous and the method reproduces it to solver tolerance. One-layer grips are
reported too: their error is a surface effect that shrinks under refinement.
"""

from __future__ import annotations

import os
import time
import warnings

import numpy as np

from ..case import Case
from ..solid import STEEL, ElasticSolid, Simulation, SolidOptions, reaction, section_average, stress
from .cases import data as builtin_case_dict
from .report import CaseResult

PAPER_DX = 0.0234  # m
PAPER_ELONGATION = 0.8566e-6  # m
PAPER_SHEAR = 18.3429e-6  # m


def _grip_layers(options: SolidOptions) -> int:
    return 2 * (int(np.ceil(options.horizon_dx - 1e-9)) - 1)


def bar_run(
    counts=(5, 11, 5),
    dx: float = PAPER_DX,
    elongation: float = PAPER_ELONGATION,
    ends: str = "roller",
    grip_layers: int | None = None,
    options: SolidOptions | None = None,
    material: ElasticSolid = STEEL,
) -> dict:
    """Solve the bar of ``cases/tension.toml`` statically, with the given changes; return the
    measured quantities (SI) and the model."""
    opts = options or SolidOptions()
    layers = _grip_layers(opts) if grip_layers is None else grip_layers
    L = counts[1] * dx
    eps = elongation / L
    d = builtin_case_dict("tension")
    d["simulation"]["dx"] = dx
    d["solid"] = dict(vars(opts))
    d["materials"] = {"steel": {"E": material.E, "nu": material.nu, "rho": material.rho}}
    d["bodies"][0]["shape"] = {"type": "box", "counts": list(counts)}
    for r in d["regions"]:
        r["depth"] = layers
    for c in d["conditions"]:
        c["gradient"] = [[0.0, 0.0, 0.0], [0.0, eps, 0.0], [0.0, 0.0, 0.0]]
        c["origin"] = [0.0, 0.5 * L, 0.0]
        c["components"] = [1] if ends == "roller" else [0, 1, 2]
    d.pop("output", None)
    case = Case.from_dict(d)
    model = case.build()
    sim = Simulation(model, log=None)
    info = sim.solve_static(tol=case.spec.simulation.tol, solver=case.spec.simulation.solver)
    sig = stress(model, sim.state)
    mid = section_average(model, sig, 1, 0.5 * L)
    X, u = model.X, sim.state.u
    sec = np.abs(X[:, 1] - 0.5 * L) <= 0.5 * dx
    widths = []
    for ax in (0, 2):
        xs = X[sec, ax]
        hi, lo = xs >= xs.max() - 1e-9, xs <= xs.min() + 1e-9
        widths.append((u[sec][hi, ax].mean() - u[sec][lo, ax].mean()) / (xs.max() - xs.min()))
    lateral = float(np.mean(widths))  # dd/d at mid-length, centre-to-centre of the outer columns
    nu_eff = -np.log1p(lateral) / np.log1p(eps)
    area = counts[0] * counts[2] * dx * dx
    return {
        "model": model,
        "eps": eps,
        "sigma_mid": float(mid[1, 1]),
        "nu_eff": float(nu_eff),
        "reaction": float(reaction(model, sim.state, "top")[1]),
        "area": area,
        "iterations": info.iterations,
        "solver": info.solver,
        "converged": info.converged,
        "grip_layers": layers,
    }


def _bar_case(name: str, sign: float) -> CaseResult:
    t0 = time.perf_counter()
    E, nu = STEEL.E, STEEL.nu
    res = CaseResult(name)
    base = bar_run(elongation=sign * PAPER_ELONGATION)
    eps = base["eps"]
    res.parameters = {
        "material": {"E": E, "nu": nu, "rho": STEEL.rho},
        "counts": [5, 11, 5],
        "dx": PAPER_DX,
        "elongation_m": sign * PAPER_ELONGATION,
        "length_m": 11 * PAPER_DX,
        "strain": eps,
        "solid": vars(base["model"].options),
        "grip_layers": base["grip_layers"],
        "iterations": base["iterations"],
        "static_solver": base["solver"],
        "paper": {"sigma_MPa": 1.4758, "nu_eff": 0.34125},
    }
    s_ref = E * eps
    res.add(
        "sigma_axial", base["sigma_mid"], s_ref, 0.005, "roller ends, mid-length section vs E*eps"
    )
    res.add(
        "reaction",
        base["reaction"],
        s_ref * base["area"],
        0.005,
        "roller ends, grip force vs E*eps*A",
    )
    res.add(
        "nu_eff",
        base["nu_eff"],
        nu,
        0.01,
        "roller ends, eq. 12 at mid-length vs nu (paper: 0.341, 13 %)",
    )
    res.add("paper.nu_eff", 0.34125, nu, None, "the paper's nu_eff (its §4.1): 13 % off")
    res.add(
        "paper.sigma_axial",
        1.4758e6 * sign,
        s_ref,
        None,
        "the paper's stress figure against E*eps of its own inputs: it does not follow from them",
    )
    for counts, tag in (((5, 11, 5), "5x11x5"), ((10, 22, 10), "10x22x10")):
        dx = PAPER_DX * 5 / counts[0]
        thin = bar_run(counts, dx, sign * PAPER_ELONGATION, grip_layers=1)
        res.add(
            f"thin_grip_{tag}.sigma_axial",
            thin["sigma_mid"],
            s_ref,
            None,
            "one-layer roller grips: a surface error that shrinks with refinement",
        )
        res.add(f"thin_grip_{tag}.nu_eff", thin["nu_eff"], nu, None, "one-layer roller grips")
        cl = bar_run(counts, dx, sign * PAPER_ELONGATION, ends="clamped")
        res.add(
            f"clamped_{tag}.sigma_axial",
            cl["sigma_mid"],
            s_ref,
            None,
            "clamped ends, mid-length; reference is the long-bar (Saint-Venant) limit E*eps, "
            "which a bar of L/d = 2.2 does not reach",
        )
        res.add(f"clamped_{tag}.nu_eff", cl["nu_eff"], nu, None, "clamped ends, mid-length vs nu")
    refined = bar_run((10, 22, 10), PAPER_DX / 2, sign * PAPER_ELONGATION)
    res.add(
        "refined_10x22x10.sigma_axial", refined["sigma_mid"], s_ref, 0.005, "roller ends, refined"
    )
    res.add("refined_10x22x10.nu_eff", refined["nu_eff"], nu, 0.01, "roller ends, refined")
    # the paper-literal pair springs, side by side: nu is pinned to the lattice's 1/4
    pair = SolidOptions(model="pair_bond")
    with warnings.catch_warnings():  # the pinned nu is the point of this comparison
        warnings.simplefilter("ignore", UserWarning)
        pb = bar_run(elongation=sign * PAPER_ELONGATION, options=pair)
        pb2 = bar_run((10, 22, 10), PAPER_DX / 2, sign * PAPER_ELONGATION, options=pair)
    nu_lattice = pb["model"].nu_pinned
    res.add(
        "pair_bond.nu_eff",
        pb["nu_eff"],
        nu,
        None,
        "paper-literal central springs at the paper's resolution, against the material's nu: "
        "the expected limitation (softer surface bonds also shift it)",
    )
    res.add("pair_bond_10x22x10.nu_eff", pb2["nu_eff"], nu, None, "pair springs, refined")
    # the surface effect of a bond model falls like dx: Richardson-extrapolate to dx -> 0
    res.add(
        "pair_bond.nu_extrapolated",
        2 * pb2["nu_eff"] - pb["nu_eff"],
        nu_lattice,
        0.02,
        f"pair springs extrapolated to dx -> 0 against the lattice's pinned value {nu_lattice:g} "
        f"(Cauchy relation lambda = G), not the material's {nu}",
    )
    res.add(
        "pair_bond.sigma_axial",
        pb["sigma_mid"],
        s_ref,
        None,
        "pair springs calibrated to E (virial stress); surface particles miss bonds",
    )
    res.add(
        "pair_bond.sigma_extrapolated",
        2 * pb2["sigma_mid"] - pb["sigma_mid"],
        s_ref,
        0.01,
        "pair springs extrapolated to dx -> 0 against E*eps",
    )
    res.wall_time_s = time.perf_counter() - t0
    return res


def _bar_figure(res: CaseResult, out_dir: str | None) -> CaseResult:
    if out_dir is None:
        return res
    from .plots import bar_chart

    rows = [
        ("paper (pair contact)", "paper.nu_eff"),
        ("roller 5x11x5", "nu_eff"),
        ("roller 10x22x10", "refined_10x22x10.nu_eff"),
        ("thin grip 5x11x5", "thin_grip_5x11x5.nu_eff"),
        ("thin grip 10x22x10", "thin_grip_10x22x10.nu_eff"),
        ("clamped 5x11x5", "clamped_5x11x5.nu_eff"),
        ("clamped 10x22x10", "clamped_10x22x10.nu_eff"),
        ("pair bond 5x11x5", "pair_bond.nu_eff"),
        ("pair bond 10x22x10", "pair_bond_10x22x10.nu_eff"),
        ("pair bond dx->0", "pair_bond.nu_extrapolated"),
    ]
    path = os.path.join(out_dir, f"{res.case}_nu.png")
    res.figures.append(
        bar_chart(
            res,
            rows,
            STEEL.nu,
            "effective Poisson ratio (eq. 12)",
            f"{res.case}: lateral contraction of the paper's bar",
            path,
            [(0.25, "pair springs pinned at 1/4")],
        )
    )
    return res


def tension(out_dir: str | None = None) -> CaseResult:
    """The paper's bar pulled 0.8566 um."""
    return _bar_figure(_bar_case("tension", +1.0), out_dir)


def compression(out_dir: str | None = None) -> CaseResult:
    """The paper's bar pushed 0.8566 um."""
    return _bar_figure(_bar_case("compression", -1.0), out_dir)


def shear_run(
    counts=(11, 3, 3),
    dx: float = PAPER_DX,
    delta: float = PAPER_SHEAR,
    options: SolidOptions | None = None,
) -> dict:
    """Simple shear: bottom layer fixed, top layer moved along x; the z faces and x ends free.

    ``delta`` [m] is the shear displacement of the top face relative to the bottom face, so
    gamma = delta / H with H = counts[1] * dx the block's real height; the grip layers get the
    matching affine field u_x = gamma (Y - Y_bottom) at their centres.
    """
    H = counts[1] * dx
    gamma = delta / H
    d = builtin_case_dict("shear")
    d["simulation"]["dx"] = dx
    d["solid"] = dict(vars(options or SolidOptions()))
    d["bodies"][0]["shape"] = {"type": "box", "counts": list(counts)}
    for c in d["conditions"]:
        c["gradient"] = [[0.0, gamma, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
        c["origin"] = [0.0, 0.5 * dx, 0.0]
    d.pop("output", None)
    case = Case.from_dict(d)
    model = case.build()
    sim = Simulation(model, log=None)
    info = sim.solve_static(tol=case.spec.simulation.tol, solver=case.spec.simulation.solver)
    sig = stress(model, sim.state)
    Lx = counts[0] * dx
    tau_mid = section_average(model, sig, 0, 0.5 * Lx)[0, 1]
    tau_max = float(np.max(sig[:, 0, 1]))
    R = reaction(model, sim.state, "top")[0]
    return {
        "model": model,
        "gamma": gamma,
        "H": H,
        "tau_mid": float(tau_mid),
        "tau_max": tau_max,
        "tau_reaction": float(R / (counts[0] * counts[2] * dx * dx)),
        "iterations": info.iterations,
        "solver": info.solver,
    }


def shear(out_dir: str | None = None) -> CaseResult:
    """The paper's 11 x 3 x 3 block sheared 18.3429 um."""
    t0 = time.perf_counter()
    r = shear_run()
    G = STEEL.G
    res = CaseResult("shear")
    res.parameters = {
        "counts": [11, 3, 3],
        "dx": PAPER_DX,
        "delta_m": PAPER_SHEAR,
        "height_m": r["H"],
        "gamma": r["gamma"],
        "G": G,
        "solid": vars(r["model"].options),
        "iterations": r["iterations"],
        "static_solver": r["solver"],
        "paper": {"height_m": 0.093619, "gamma": 1.9593e-4, "tau_MPa": 15.8993},
    }
    ref = G * r["gamma"]
    res.add(
        "tau",
        r["tau_mid"],
        ref,
        0.01,
        "mid-length section average vs G*gamma, gamma = delta/(3 dx)",
    )
    res.add(
        "tau_max", r["tau_max"], ref, None, "largest particle shear stress (the paper's measure)"
    )
    res.add(
        "tau_from_reaction",
        r["tau_reaction"],
        ref,
        None,
        "grip force / grip area: high, since with one-layer grips the grip particles' cut bond "
        "families overstate the force they pass on (the mid-length stress is unaffected)",
    )
    res.add(
        "paper.tau",
        15.8993e6,
        G * 1.9593e-4,
        None,
        "the paper's figure against its own G*gamma with H = 4 dx (the model is 3 dx high)",
    )
    res.wall_time_s = time.perf_counter() - t0
    if out_dir is not None:
        from .plots import bar_chart

        rows = [
            ("paper: numerical", "paper.tau"),
            ("mid-length section", "tau"),
            ("largest particle", "tau_max"),
            ("grip force / area", "tau_from_reaction"),
        ]
        res.figures.append(
            bar_chart(
                res,
                rows,
                ref,
                "shear stress [Pa]",
                "shear: the paper's 11 x 3 x 3 block, gamma = delta / (3 dx)",
                os.path.join(out_dir, "shear_tau.png"),
                [(G * 1.9593e-4, "paper's own G*gamma (H = 4 dx)")],
            )
        )
    return res
