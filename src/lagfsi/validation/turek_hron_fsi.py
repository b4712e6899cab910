"""Turek & Hron's FSI tests: the elastic flag behind the cylinder in a channel flow
(docs/validation.md §11; ``cases/turek_hron_fsi1.toml``, ``..._fsi2.toml``, ``..._fsi3.toml``).

Reference (S. Turek, J. Hron, "Proposal for numerical benchmarking of fluid-structure
interaction between an elastic object and laminar incompressible flow", in H.-J. Bungartz,
M. Schäfer (eds.), *Fluid-Structure Interaction*, Lecture Notes in Computational Science and
Engineering 53, Springer 2006, 371–385, tables of FSI1-3): point A is the flag's free end at
(0.6, 0.2) m. FSI1 is steady (Re = 20): A moves u_x = 0.0227 mm, u_y = 0.8209 mm; the fluid's
force on cylinder and flag together is a drag of 14.295 N/m and a lift of 0.7638 N/m. FSI2
(a flag 10 times as dense as the water, Re = 100) and FSI3 (a stiffer flag as light as the
water, Re = 200) swing periodically; the paper gives each quantity's mean and amplitude,
(max + min) / 2 and (max - min) / 2 of a cycle, and its frequency (:func:`oscillation`).

The force on the cylinder is the reaction of its wall particles' terms in the fluid's momentum
equation, the flag's the interface force on its particles
(:meth:`~lagfsi.fsi.CoupledSimulation.wall_forces`); point A's displacement is extended from
the two particles of the flag's last column next to it (:func:`~.turek_hron.point_a`). FSI1's
are means over a window once the flow has settled: SPH forces carry particle noise.
"""

from __future__ import annotations

import os
import time

import numpy as np

from ..case import Case
from ..io import atomic_path
from .cases import data as builtin_case_dict
from .report import CaseResult
from .turek_hron import POINT_A, point_a

#: Turek & Hron 2006, FSI1: point A [m], drag and lift on cylinder + flag [N/m].
FSI1 = {"ux": 0.0227e-3, "uy": 0.8209e-3, "drag": 14.295, "lift": 0.7638}
#: Turek & Hron 2006, the periodic states of FSI2 and FSI3: (mean, amplitude, frequency [Hz])
#: of point A's u_x and u_y [m] and of the drag and lift on cylinder + flag [N/m].
FSI2 = {"ux": (-14.58e-3, 12.44e-3, 3.8), "uy": (1.23e-3, 80.6e-3, 2.0),
        "drag": (208.83, 73.75, 3.8), "lift": (0.88, 234.2, 2.0)}  # fmt: skip
FSI3 = {"ux": (-2.69e-3, 2.53e-3, 10.9), "uy": (1.48e-3, 34.38e-3, 5.3),
        "drag": (457.3, 22.66, 10.9), "lift": (2.22, 149.78, 5.3)}  # fmt: skip


def fsi_series(name: str, t_end: float | None = None, sample_dt: float = 0.02,
               start: float = 0.0, save: str | None = None) -> dict:  # fmt: skip
    """Run the built-in case file ``name`` (turek_hron_fsi1, ...) to ``t_end`` [s] (default:
    its end_time), sampling point A's displacement (n, 2) [m] and the force on cylinder + flag
    (n, 2) [N/m] every ``sample_dt`` [s] from ``start``; with ``save``, the samples so far go
    to that .npz (atomically) after every sample, so a long run can be watched."""
    d = builtin_case_dict(name)
    if t_end is not None:
        d["simulation"]["end_time"] = t_end
    case = Case.from_dict(d)
    t_end = case.spec.simulation.end_time
    sim = case.build(log=None)
    near = np.argsort(np.linalg.norm(sim.solid.model.X - POINT_A, axis=1))[:2]
    t0 = time.perf_counter()
    times, disp, force = [], [], []
    dt = sim.dt
    sim.run(steps=max(round(start / dt), 0))
    for t in np.arange(start + sample_dt, t_end + 0.5 * sample_dt, sample_dt):
        sim.run(steps=max(round(t / dt) - sim.step, 0))
        f = sim.wall_forces()
        force.append(f["cylinder"] + f["solid"])
        disp.append(point_a(sim.solid, near))
        times.append(sim.t)
        if save is not None:
            with atomic_path(save, suffix=".npz") as tmp:
                np.savez(tmp, t=np.array(times), disp=np.array(disp), force=np.array(force),
                         wall_s=time.perf_counter() - t0)  # fmt: skip
    fs = sim.fstate
    m = float(np.sum(fs.mass[: fs.n_fluid][fs.zone == 0]))
    return {
        "t": np.array(times), "disp": np.array(disp), "force": np.array(force),
        "steps": sim.step, "substeps": sim.substeps, "wall_s": time.perf_counter() - t0,
        "n_fluid": fs.n_fluid, "n_solid": sim.solid.model.n, "domain_mass": m,
        "across": 4, "dx": case.spec.simulation.dx, "c0": case.spec.liquid.c0,
    }  # fmt: skip


def fsi1_run(t_end: float | None = None, window: tuple[float, float] = (6.0, 8.0),
             sample_dt: float = 0.02) -> dict:  # fmt: skip
    """FSI1 to the end of ``window`` [s] (or ``t_end``), sampled every ``sample_dt`` [s]
    inside it (:func:`fsi_series`)."""
    if t_end is not None:
        window = (min(window[0], 0.5 * t_end), t_end)
    return fsi_series("turek_hron_fsi1", window[1], sample_dt, start=window[0])


def oscillation(t: np.ndarray, y: np.ndarray) -> dict:
    """Mean, amplitude and frequency [Hz] of a periodic signal y(t) sampled uniformly, as
    Turek & Hron define them: the frequency the spectrum's peak (a Hann window, zero-padded
    eightfold, refined by a parabola through the peak's log-magnitudes), and over each of the
    last whole periods of the record, mean = (max + min) / 2 and amplitude = (max - min) / 2,
    averaged. NaNs where the record holds fewer than two periods."""
    nan = {"mean": float("nan"), "amplitude": float("nan"), "frequency": float("nan"),
           "cycles": 0}  # fmt: skip
    n = len(y)
    if n < 8:
        return nan
    dt = (t[-1] - t[0]) / (n - 1)
    pad = 8 * n
    mag = np.abs(np.fft.rfft((y - np.mean(y)) * np.hanning(n), pad))
    freq = np.fft.rfftfreq(pad, dt)
    first = int(np.searchsorted(freq, 2.0 / (t[-1] - t[0])))  # two periods in the record
    k = first + int(np.argmax(mag[first:]))
    if k <= first or k == len(mag) - 1:  # no peak: the record's own drift
        return nan
    la, lb, lc = np.log(mag[k - 1 : k + 2] + 1e-300)
    shift = 0.5 * (la - lc) / (la - 2 * lb + lc) if la - 2 * lb + lc != 0 else 0.0
    f = float(freq[k] + shift * (freq[1] - freq[0]))
    cycles = int((t[-1] - t[0]) * f)
    if cycles < 2:
        return nan
    means, amps = [], []
    for c in range(cycles):
        seg = y[(t >= t[-1] - (c + 1) / f) & (t <= t[-1] - c / f)]
        means.append(0.5 * (seg.max() + seg.min()))
        amps.append(0.5 * (seg.max() - seg.min()))
    return {"mean": float(np.mean(means)), "amplitude": float(np.mean(amps)), "frequency": f,
            "cycles": cycles}  # fmt: skip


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


#: The judged rows of the periodic cases and their tolerances: u_y's amplitude and frequency,
#: u_x's mean (the issue's targets); the other means, amplitudes and frequencies are info.
PERIODIC_TARGETS = {("uy", "amplitude"): 0.10, ("uy", "frequency"): 0.05, ("ux", "mean"): 0.15}
#: The channel's height [m]: its first transverse acoustic mode, c0 / (2 H), rings in the
#: weakly compressible water (18 Hz in FSI2, 37 Hz in FSI3) and swamps the lift.
CHANNEL_HEIGHT = 0.41


def low_pass(y: np.ndarray, dt: float, cutoff: float) -> np.ndarray:
    """y (n, ...) sampled every ``dt`` [s] without its content above ``cutoff`` [Hz], along
    its first axis: a 4th-order Butterworth filter run forward and back (no phase shift;
    scipy.signal.filtfilt)."""
    from scipy.signal import butter, filtfilt

    b, a = butter(4, cutoff, fs=1.0 / dt)
    return filtfilt(b, a, y, axis=0)


def filtered_forces(r: dict) -> tuple[np.ndarray, float]:
    """The series' forces (n, 2) [N/m] low-passed below half the channel's acoustic
    frequency, c0 / (4 H) (r["c0"] the sound speed [m/s]), and that cutoff [Hz]."""
    cutoff = 0.25 * r["c0"] / CHANNEL_HEIGHT
    dt = float(np.median(np.diff(r["t"])))
    return low_pass(r["force"], dt, cutoff), cutoff


def periodic_result(name: str, ref: dict, r: dict, window: float) -> CaseResult:
    """The rows of a periodic case (FSI2, FSI3) from its series ``r`` (:func:`fsi_series`):
    each quantity's mean, amplitude and frequency (:func:`oscillation`) over the last
    ``window`` [s], against ``ref`` (FSI2 / FSI3).

    The forces are low-passed below half the channel's acoustic frequency c0 / (2 H) first
    (:func:`filtered_forces`): that mode is the water's compressibility, not the benchmark's
    incompressible flow."""
    res = CaseResult(name)
    t = r["t"]
    inside = t >= t[-1] - window
    force, cutoff = filtered_forces(r)
    signals = {"ux": r["disp"][:, 0], "uy": r["disp"][:, 1],
               "drag": force[:, 0], "lift": force[:, 1]}  # fmt: skip
    w = f"t = {t[-1] - window:.1f}-{t[-1]:.1f} s"
    for q, y in signals.items():
        osc = oscillation(t[inside], y[inside])
        unit = "m" if q in ("ux", "uy") else "N/m"
        what = f"point A's {q[0]}_{q[1]}" if unit == "m" else f"the {q} on cylinder + flag"
        if unit == "N/m":
            what += f" below {cutoff:.1f} Hz"
        for i, part in enumerate(("mean", "amplitude", "frequency")):
            res.add(f"{q}.{part}", osc[part], ref[q][i], PERIODIC_TARGETS.get((q, part)),
                    f"{what}: {part} [{'Hz' if part == 'frequency' else unit}] over "
                    f"{osc['cycles']} cycles, {w}")  # fmt: skip
    return res


def turek_hron_periodic(name: str, ref: dict, window: float, sample_dt: float,
                        out_dir: str | None = None) -> CaseResult:  # fmt: skip
    """Run the periodic case file ``name`` from rest, sampled every ``sample_dt`` [s], and
    judge its last ``window`` [s] (:func:`periodic_result`); with ``out_dir`` the history
    beside the reference bands (``name``.png), and the samples saved there as the run goes
    (``name``_series.npz: t, disp, force; what a run that stops early leaves)."""
    t0 = time.perf_counter()
    save = None if out_dir is None else os.path.join(out_dir, f"{name}_series.npz")
    r = fsi_series(name, sample_dt=sample_dt, save=save)
    res = periodic_result(name, ref, r, window)
    res.parameters = {
        "dx": r["dx"], "particles_across_flag": r["across"], "c0": r["c0"],
        "fluid_rows_at_end": r["n_fluid"], "solid_particles": r["n_solid"],
        "window_s": window, "sample_dt_s": sample_dt, "steps": r["steps"],
        "solid_substeps": r["substeps"], "run_s": r["wall_s"],
    }  # fmt: skip
    if out_dir is not None:
        res.figures.append(plot_periodic(r, ref, name, os.path.join(out_dir, f"{name}.png")))
    res.wall_time_s = time.perf_counter() - t0
    return res


def plot_periodic(r: dict, ref: dict, name: str, path: str) -> str:
    """Point A's u_x, u_y and the drag and lift over time (the forces raw in grey and
    low-passed as judged), the reference's band (mean +- amplitude) dotted, as a PNG at
    ``path``."""
    from .plots import plt, save_figure

    fig, axes = plt.subplots(2, 2, figsize=(10.0, 6.0), sharex=True)
    force, cutoff = filtered_forces(r)
    series = [("ux", 1e3 * r["disp"][:, 0], 1e3, "u_x(A) [mm]"),
              ("uy", 1e3 * r["disp"][:, 1], 1e3, "u_y(A) [mm]"),
              ("drag", force[:, 0], 1.0, f"drag [N/m], below {cutoff:.1f} Hz"),
              ("lift", force[:, 1], 1.0, f"lift [N/m], below {cutoff:.1f} Hz")]  # fmt: skip
    for c, (ax, (q, y, scale, label)) in enumerate(zip(axes.flat, series, strict=True)):
        if c >= 2:  # the raw force behind, the axis fitted to the filtered one
            ax.plot(r["t"], r["force"][:, c - 2], lw=0.3, color="0.8")
            lo, hi = np.percentile(y, [0.1, 99.9])
            ax.set_ylim(lo - 0.25 * (hi - lo), hi + 0.25 * (hi - lo))
        ax.plot(r["t"], y, lw=0.6)
        mean, amp, _ = ref[q]
        for level in (mean - amp, mean, mean + amp):
            ax.axhline(scale * level, color="k", ls=":", lw=0.8)
        ax.set_ylabel(label)
    for ax in axes[1]:
        ax.set_xlabel("t [s]")
    fig.suptitle(f"Turek & Hron {name[-4:].upper()}, {r['across']} particles across the flag "
                 "(dotted: the reference's mean and mean +- amplitude)", fontsize=9)  # fmt: skip
    return save_figure(fig, path)


def turek_hron_fsi2(out_dir: str | None = None) -> CaseResult:
    """FSI2 from rest to 15 s, judged over the last 5 s: u_y(A)'s amplitude within 10 % and
    frequency within 5 %, u_x(A)'s mean within 15 % (docs/validation.md §11.2)."""
    return turek_hron_periodic("turek_hron_fsi2", FSI2, 5.0, 0.005, out_dir)


def turek_hron_fsi3(out_dir: str | None = None) -> CaseResult:
    """FSI3 from rest to 8 s, judged over the last 2 s: u_y(A)'s amplitude within 10 % and
    frequency within 5 %, u_x(A)'s mean within 15 % (docs/validation.md §11.2)."""
    return turek_hron_periodic("turek_hron_fsi3", FSI3, 2.0, 0.002, out_dir)
