"""The paper's vessel bursts (docs/validation.md §15): the water-filled steel ring of §5, its
steel given a fracture energy, pressurised until it breaks.

Reference: the ring bursts where Lamé's solution first meets the fracture criterion at the
inner wall, the hoop strain u(a)/a reaching the critical stretch s0 (the bonds along the hoop
stretch by the hoop strain): p* = s0 a / u(a; p = 1 Pa), the water's pressure at
equilibrium. Plane strain, the polar (body-fitted) ring of §5 judged, the paper's lattice ring
shown.

- ``criterion``: the coupled vessel is linear until a bond breaks, so one equilibrium below
  the burst gives the model's burst pressure, p s0 / s_max (s_max the most stretched bond;
  judged, 5 %).
- ``sweep``: runs from initial pressures around the one whose coupled equilibrium is p*
  (each on a Dask worker), each with a drag that damps the ring's breathing beyond critical,
  so the pressure arrives without the overshoot of a sudden load: which burst (a bond broke)
  and which held. The burst pressure is the midpoint of the highest equilibrium pressure that
  held and the lowest that burst (the coupled equilibrium of §5 for a run that burst, since it
  never reaches one; judged, 5 %).

- ``pumped``: water pumped in from 1 atm, no drag, until the ring bursts and on past it
  while the water escapes (:mod:`.burst_run`): the pressure before the burst against the
  quasi-static equilibrium of the mass pumped in, the pressure at the first break against p*
  (judged, 2 % and 5 %), and a movie of the run.
"""

from __future__ import annotations

import dataclasses
import math
import os
import time

import numpy as np

from ..errors import SimulationError
from ..fluid import WATER
from ..run import local_cluster
from ..solid import STEEL, bond_stretches
from .burst_run import SETTLE, _vessel, past_burst, plot_pumped
from .lame import PAPER_DX, PAPER_N_INNER, PAPER_N_WALL, lame, ring_compliance
from .lame import vessel_equilibrium as coupled_equilibrium
from .report import CaseResult

#: The steel's fracture energy [J/m^2] (maraging steel 18Ni(300), as in the Kalthoff-Winkler
#: case, docs/validation.md §12.5); the criterion gives its critical stretch at dx.
FRACTURE_ENERGY = 2.2e4
BREAKABLE_STEEL = dataclasses.replace(STEEL, fracture_energy=FRACTURE_ENERGY)
#: Pressure [Pa] of the run that gives the model's criterion (well below the burst).
PROBE_PRESSURE = 10e6
#: The sweep's initial pressures, over the one whose coupled equilibrium is Lamé's p*.
SWEEP = (0.90, 0.95, 0.98, 1.02, 1.05, 1.10)
#: The sweep's drag [1/s]: over twice the breathing frequency (~9e3 rad/s), overdamped.
SWEEP_DRAG = 2e4
A, B = PAPER_N_INNER * PAPER_DX, (PAPER_N_INNER + PAPER_N_WALL) * PAPER_DX


def lame_burst(s0: float) -> float:
    """Lamé's burst pressure p* [Pa]: the hoop strain at r = a reaches ``s0`` (plane strain)."""
    m = BREAKABLE_STEEL
    return s0 * A / float(lame(A, A, B, 1.0, m.E, m.nu, "strain")["u"])


def initial_for(p_eq: float) -> float:
    """The initial gauge pressure [Pa] whose coupled equilibrium (§5) is ``p_eq``: §5's
    p = K[(1 + p0/K)(a/(a + c p))^2 - 1] solved for p0 (c the ring's compliance)."""
    m = BREAKABLE_STEEL
    c = ring_compliance(A, B, m.E, m.nu, "strain")
    K = WATER.K
    return K * ((1 + p_eq / K) * ((A + c * p_eq) / A) ** 2 - 1)


def burst_run(p0: float, layout: str = "polar", drag: float = SWEEP_DRAG,
              max_steps: int = 4000) -> dict:  # fmt: skip
    """One vessel from initial pressure ``p0`` [Pa] to equilibrium (or its burst): the
    equilibrium pressure [Pa], bonds broken, most stretched bond, critical stretch, status."""
    v = _vessel()
    sim = v.build_vessel("strain", p0, "wall", layout, material=BREAKABLE_STEEL)
    s0 = float(np.min(sim.solid.model.critical_stretch))
    status = "held"
    try:
        out = v.solve_vessel(sim, drag=drag, max_steps=max_steps)
        p = out["p"]
    except SimulationError as exc:
        status, p = f"failed: {str(exc)[:120]}", math.nan
    broken = int(np.isfinite(sim.solid.state.bond_broken_t).sum() // 2)
    if broken:
        status = "burst" if not status.startswith("failed") else f"burst, then {status}"
    s_max = float(np.max(bond_stretches(sim.solid.model, sim.solid.state.u)))
    return {"p0": p0, "p": p, "broken": broken, "s_max": s_max, "s0": s0, "status": status,
            "t": sim.t}  # fmt: skip


def _sweep(p0s: list[float], workers: int) -> list[dict]:
    with local_cluster(workers) as client:
        return client.gather(client.map(burst_run, p0s, pure=False))


def vessel_burst(out_dir: str | None = None, workers: int = 2, pumped: bool = True) -> CaseResult:
    """The case (module docstring)."""
    start = time.perf_counter()
    res = CaseResult("vessel_burst")
    probe = {lay: burst_run(PROBE_PRESSURE, lay, drag=1000.0, max_steps=12_000)
             for lay in ("polar", "lattice")}  # fmt: skip
    s0 = probe["polar"]["s0"]
    p_star = lame_burst(s0)
    res.parameters = {"fracture_energy_J_m2": FRACTURE_ENERGY, "s0": s0, "lame_burst_Pa": p_star,
                      "sweep_drag_per_s": SWEEP_DRAG, "a_m": A, "b_m": B}  # fmt: skip
    for lay, run in probe.items():
        judged = lay == "polar"
        res.add(f"criterion.{lay}", run["p"] * run["s0"] / run["s_max"], p_star,
                0.05 if judged else None,
                f"p s0 / s_max at the equilibrium from {PROBE_PRESSURE / 1e6:g} MPa (p = "
                f"{run['p']:.4g} Pa, s_max = {run['s_max']:.4g}) against Lamé's p* = s0 a / u(a)"
                + ("" if judged else " [the paper's lattice ring, whose staircase concentrates "
                   "the strain: shown, target not applied]"))  # fmt: skip
    p0s = [f * initial_for(p_star) for f in SWEEP]
    runs = sorted(_sweep(p0s, workers), key=lambda r: r["p0"])
    held = [r for r in runs if r["status"] == "held"]
    burst = [r for r in runs if r["broken"] > 0]
    mat = BREAKABLE_STEEL
    ref_p = {r["p0"]: coupled_equilibrium(A, B, r["p0"], WATER.K, mat.E, mat.nu, "strain")[0]
             for r in runs}  # fmt: skip
    res.parameters["sweep"] = [{k: r[k] for k in ("p0", "p", "broken", "status")} for r in runs]
    if held and burst and max(r["p0"] for r in held) < min(r["p0"] for r in burst):
        hi_held = max(held, key=lambda r: r["p0"])
        lo_burst = min(burst, key=lambda r: r["p0"])
        p_burst = 0.5 * (hi_held["p"] + ref_p[lo_burst["p0"]])
        note = (
            f"held up to p = {hi_held['p']:.4g} Pa, burst from p = {ref_p[lo_burst['p0']]:.4g}"
            f" Pa (coupled equilibrium of p0 = {lo_burst['p0']:.4g} Pa): the midpoint"
        )
    else:
        p_burst = math.nan
        note = f"the sweep did not bracket the burst: {[r['status'] for r in runs]}"
    res.add(
        "sweep.burst_pressure",
        p_burst,
        p_star,
        0.05,
        f"{note}; {len(runs)} runs on {workers} Dask workers, drag {SWEEP_DRAG:g} 1/s",
    )
    if pumped:
        _pumped(res, p_star, out_dir)
    res.wall_time_s = time.perf_counter() - start
    return res


def _pumped(res: CaseResult, p_star: float, out_dir: str | None) -> None:
    """The pumped run past the burst (:mod:`.burst_run`) into ``res``."""
    run = past_burst(p_star, BREAKABLE_STEEL, A, B, out_dir)
    s = run["series"]
    before = (s[:, 3] == 0) & (s[:, 0] > SETTLE)
    dev = float(np.max(np.abs(s[before, 1] - s[before, 2]))) / p_star if before.any() else math.nan
    res.parameters["pumped"] = {
        "mass_rate_kg_per_m_s": run["rate"], "pump_stops_s": run["t_stop"],
        "first_break_s": run["t_break"], "end_s": float(s[-1, 0]),
        "water_particles": run["n_fluid"], "bonds_broken_end": int(s[-1, 3]),
        "wall_s": run["wall_time_s"],
    }  # fmt: skip
    res.add("pumped.follows_equilibrium", dev, 0.0, 0.02,
            "largest |p - p_qs| / p* before the first break (after the first "
            f"{SETTLE * 1e3:g} ms): p the mean water pressure of the pumped run, p_qs the "
            "coupled equilibrium of the water pumped in (mass balance, EOS, Lamé)")  # fmt: skip
    res.add("pumped.burst_pressure", run["p_break"], p_star, 0.05,
            f"the mean water pressure at the last record before the first break "
            f"(t = {run['t_break'] * 1e3:.3g} ms; records every 10 fluid steps) against Lamé's "
            "p*; no drag, the pump's ramp 10 ms against the ring's breathing period ~0.7 ms")  # fmt: skip
    res.add("pumped.water_escaped", float(s[-1, 4]) / run["n_fluid"], 0.0, None,
            f"the fraction of the water outside the ring's outer radius at "
            f"t = {s[-1, 0] * 1e3:.3g} ms: it escapes through the cracks")  # fmt: skip
    res.add(
        "pumped.water_mass",
        run["mass_end"],
        run["mass_expected"],
        None,
        "the water's mass at the end against M0 + Q t_pump (the pump's mass balance)",
    )
    if out_dir is not None:
        res.figures.append(plot_pumped(run, p_star, os.path.join(out_dir, "vessel_pumped.png")))
        res.figures.append(run["movie"])
