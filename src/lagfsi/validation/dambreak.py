"""The dam break (docs/validation.md §7): a water column collapsing in a tank.

Reference: Martin & Moyce 1952 (Phil. Trans. R. Soc. A 244:312, Part IV, column a = 2.25 in,
height 2a): surge-front Z = z/a against T = t sqrt(2 g / a), the data below.

The experiment's gate was not removed at once: a bound on its opening time (Lauber & Hager
1998) is sqrt(2 h0 / g), 2.8 in T for h0 = 2a, while the model releases the column instantly.
The published comparison of Lethe's dam-break example (a VOF code, the same data) adds a
constant RELEASE_OFFSET = 0.175 to the simulated T; the front is judged against the data with
that offset, and the front speed dZ/dT over 1.5 <= T <= 3, which a constant offset leaves
nearly unchanged where the front moves at a steady speed, against the data's.
"""

from __future__ import annotations

import math
import os
import time

import numpy as np

from ..case import Case
from ..core import neighbor_csr
from ..fluid import FluidOptions, FluidSimulation, leaked
from .cases import data as builtin_case_dict
from .fluid import G
from .report import CaseResult

#: Martin & Moyce 1952, surge front of a collapsing column (docs/validation.md §7).
MARTIN_MOYCE_T = np.array(
    [0.832, 1.219, 1.997, 2.547, 3.345, 4.034, 4.418, 5.091, 5.685, 6.306, 6.822]
)
MARTIN_MOYCE_Z = np.array(
    [1.217, 1.474, 2.292, 2.995, 4.134, 4.944, 5.881, 6.980, 7.945, 8.966, 9.986]
)
#: Added to the simulated T before comparing with the data: the release offset of Lethe's
#: dam-break example (docs/validation.md §7.2).
RELEASE_OFFSET = 0.175
#: The window of T over which the front speed is judged.
SPEED_WINDOW = (1.5, 3.0)


def surge_front(x: np.ndarray, h: float) -> float:
    """Largest x [m] among fluid particles with at least one fluid neighbour within 2h."""
    off, _ = neighbor_csr(x, 2.0 * h)
    connected = np.diff(off) > 0
    return float(x[connected, 0].max())


def dambreak_run(
    a: float = 0.1,
    n: int = 50,
    T_end: float = 7.0,
    tank_length: float = 12.0,
    options: FluidOptions | None = None,
    log=None,
) -> dict:
    """Collapse an a x 2a column (n x 2n particles) at the left of a tank ``tank_length`` a long.

    c0 = 10 sqrt(2 g 2a); hydrostatic initial pressure. Z = (front + dx/2) / a at the data's T
    up to ``T_end`` (``Z``), at the data's T - RELEASE_OFFSET (``Z_offset``), and a curve
    every 10 steps.
    """
    dx = a / n
    c0 = 10.0 * math.sqrt(2 * G * 2 * a)
    d = builtin_case_dict("dambreak")  # cases/dambreak.toml with these changes
    d["simulation"]["dx"] = dx
    d["liquid"]["c0"] = c0
    body = d["fluid_bodies"][0]
    body["shape"].update(lower=[0.0, 0.0], upper=[a, 2 * a])
    body["hydrostatic_surface"] = 2 * a  # p = rho0 g (2a - y)
    d["tank"].update(lower=[0.0, 0.0], upper=[tank_length * a, 3 * a])
    if options is not None:
        d["fluid"] = dict(vars(options))
    model = Case.from_dict(d).build()
    sim = FluidSimulation(model, log=log)
    t_scale = math.sqrt(a / (2 * G))  # t = T t_scale

    def Z() -> float:
        return (surge_front(sim.state.x[: model.n_fluid], model.h) + 0.5 * dx) / a

    curve = [(0.0, Z())]

    def record(s: FluidSimulation) -> None:
        curve.append((s.state.t / t_scale, Z()))

    t0 = time.perf_counter()
    data_T = MARTIN_MOYCE_T[MARTIN_MOYCE_T <= T_end]
    stops = np.unique(np.concatenate([data_T, data_T - RELEASE_OFFSET]))
    z_stop = {}
    for T in stops:
        sim.run(t_end=T * t_scale, callback=record, every=10)
        z_stop[float(T)] = Z()
    z_at = [z_stop[float(T)] for T in data_T]
    z_offset = [z_stop[float(T)] for T in data_T - RELEASE_OFFSET]
    if sim.state.t < T_end * t_scale:
        sim.run(t_end=T_end * t_scale, callback=record, every=10)
    wall_s = time.perf_counter() - t0
    leaks, _ = leaked(model, sim.state)
    return {
        "model": model,
        "Z": np.array(z_at),
        "Z_offset": np.array(z_offset),
        "curve": np.array(curve),
        "steps": sim.state.step,
        "wall_s": wall_s,
        "leaks": int(leaks.size),
        "mass": sim.fluid_mass(),
        "c0": c0,
        "dx": dx,
    }


def plot_dambreak(curve: np.ndarray, Z: np.ndarray, path: str, title: str) -> str:
    """Model Z(T) against Martin & Moyce's points, raw and with the release offset, as a PNG at
    ``path``."""
    from .plots import plt, save_figure

    fig, ax = plt.subplots(figsize=(5.5, 4.0))
    ax.plot(curve[:, 0], curve[:, 1], "-", color="C0", label="lagfsi WCSPH, instant release")
    ax.plot(curve[:, 0] + RELEASE_OFFSET, curve[:, 1], "--", color="C1",
            label=f"lagfsi, T + {RELEASE_OFFSET} (release offset)")  # fmt: skip
    ax.plot(MARTIN_MOYCE_T, MARTIN_MOYCE_Z, "o", mfc="none", color="k", label="Martin & Moyce 1952")
    ax.plot(MARTIN_MOYCE_T[: Z.size], Z, "x", color="C0", label="model at the data's T")
    ax.set_xlabel("T = t sqrt(2g/a)")
    ax.set_ylabel("Z = z/a")
    ax.set_title(title, fontsize=9)
    ax.legend()
    return save_figure(fig, path)


def dambreak(
    a: float = 0.1,
    n: int = 50,
    T_end: float = 7.0,
    out_dir: str | None = None,
    options: FluidOptions | None = None,
) -> CaseResult:
    """Martin & Moyce's collapsing column; with ``out_dir`` the plot of Z(T) against the data
    goes there as dambreak_surge_front.png (``lagfsi validate dambreak --report DIR``).

    The model runs ahead of the data, more so as it is refined (RMS for T <= 3: 14.0, 15.0,
    15.7, 16.5 % at n = 25, 34, 50, 100), and so does a peer code on the same case: PySPH's
    dam_break_2d, 11.8 % at a/dx = 34 and 13.3 % at 51, read with this front definition
    (``benchmarks/peer_dambreak_front.py``). Only more wall friction slows it: with PySPH's
    alpha = 0.1, h = 1.3 dx and the viscosity acting with the walls, lagfsi gives 8.7 % and
    10.0 %, and that friction (nu ~ alpha c0 h / 8, ~1000 times water's) fades as h -> 0.
    """
    t0 = time.perf_counter()
    res = CaseResult("dambreak")
    tank = 12.0 if T_end > 3.2 else 4.0
    r = dambreak_run(a, n, T_end, tank, options)
    m = r["model"]
    res.parameters = {
        "a_m": a,
        "column_particles": [n, 2 * n],
        "dx": r["dx"],
        "tank_length_a": tank,
        "c0": r["c0"],
        "options": vars(m.options),
        "steps": r["steps"],
        "run_s": r["wall_s"],
    }
    k = r["Z"].size
    rel = (r["Z"] - MARTIN_MOYCE_Z[:k]) / MARTIN_MOYCE_Z[:k]
    rel_offset = (r["Z_offset"] - MARTIN_MOYCE_Z[:k]) / MARTIN_MOYCE_Z[:k]
    early = MARTIN_MOYCE_T[:k] <= 3.0
    res.add(
        "Z_rms_T<=3",
        float(np.sqrt(np.mean(rel_offset[early] ** 2))),
        0.0,
        0.05,
        f"RMS relative error of the surge front against Martin & Moyce for T <= 3, the model's "
        f"T + {RELEASE_OFFSET} (the release offset of Lethe's dam-break example)",
    )
    res.add(
        "Z_rms_T<=3_raw",
        float(np.sqrt(np.mean(rel[early] ** 2))),
        0.0,
        None,
        "the same without the offset (an instant release against the experiment's gate)",
    )
    lo, hi = SPEED_WINDOW
    Tc, Zc = r["curve"][:, 0] + RELEASE_OFFSET, r["curve"][:, 1]
    inside = (Tc >= lo) & (Tc <= hi)
    data_in = (MARTIN_MOYCE_T >= lo) & (MARTIN_MOYCE_T <= hi)
    if inside.sum() >= 3 and data_in.sum() >= 2:
        slope = np.polyfit(Tc[inside], Zc[inside], 1)[0]
        slope_ref = np.polyfit(MARTIN_MOYCE_T[data_in], MARTIN_MOYCE_Z[data_in], 1)[0]
        res.add(f"front_speed_{lo}<=T<={hi}", float(slope), float(slope_ref), 0.05,
                f"dZ/dT of the model's front (its T + {RELEASE_OFFSET}) against the data's "
                f"{int(data_in.sum())} points in the window")  # fmt: skip
    res.add(
        "Z_rms_all",
        float(np.sqrt(np.mean(rel**2))),
        0.0,
        None,
        f"the same over the {k} data points up to T = {MARTIN_MOYCE_T[k - 1]}",
    )
    # the experiment's gate took time to lift: the best constant delay of the model, as info
    Tc, Zc = r["curve"][:, 0], r["curve"][:, 1]
    shifts = np.linspace(0.0, 1.0, 201)
    rms = [
        np.sqrt(np.mean((np.interp(MARTIN_MOYCE_T[:k] - d, Tc, Zc) / MARTIN_MOYCE_Z[:k] - 1) ** 2))
        for d in shifts
    ]
    best = int(np.argmin(rms))
    res.add(
        "Z_rms_all_delayed",
        float(rms[best]),
        0.0,
        None,
        f"the same after delaying the model by the best constant dT = {shifts[best]:.3f} "
        "(the gate's lifting time is not modelled); not a target",
    )
    late = MARTIN_MOYCE_T[:k] >= 4.0
    if late.sum() >= 3:
        slope = np.polyfit(MARTIN_MOYCE_T[:k][late], r["Z"][late], 1)[0]
        slope_ref = np.polyfit(MARTIN_MOYCE_T[:k][late], MARTIN_MOYCE_Z[:k][late], 1)[0]
        res.add("front_speed_T>=4", slope, slope_ref, None, "dZ/dT fitted over T >= 4")
    for T, z, zref in zip(MARTIN_MOYCE_T[:k], r["Z"], MARTIN_MOYCE_Z[:k], strict=True):
        res.add(f"Z(T={T})", z, zref, None, "surge front z/a vs Martin & Moyce")
    res.add(
        "leaks", r["leaks"], 0.0, 0.0, "fluid particles more than dx/2 inside a wall at the end"
    )
    if out_dir is not None:
        title = f"dam break a = {a} m, {n} x {2 * n} particles, c0 = {r['c0']:.3g} m/s"
        path = os.path.join(out_dir, "dambreak_surge_front.png")
        res.figures.append(plot_dambreak(r["curve"], r["Z"], path, title))
    res.wall_time_s = time.perf_counter() - t0
    return res
