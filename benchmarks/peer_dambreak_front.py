"""The dam-break surge front of lagfsi and of PySPH against Martin & Moyce 1952 (accuracy).

    bash benchmarks/install_pysph.sh .venv-pysph
    python benchmarks/peer_dambreak_front.py --pysph .venv-pysph [--dx 0.03 0.02]

Why: lagfsi's `validate dambreak` misses its target (RMS error of Z under 5 % for T <= 3)
by running ahead of the data. This runs a peer WCSPH code on the same case, so that the miss
can be told apart from a fault of lagfsi's.

PySPH's ``dam_break_2d`` is Martin & Moyce's n^2 = 2 column (1 m wide, 2 m high, in a 4 m
tank): its WCSPH scheme (Tait, Monaghan alpha = 0.1, WendlandQuintic, h = 1.3 dx, PEC
integrator, boundary particles in the sums), run to t = 0.75 s (T = 3.3) at each ``--dx``,
with h and m reset to that dx (peers.md; the stock dx = 0.03 needs no reset). Its output
every 100 steps is read back and the front found as lagfsi's validation finds it
(:func:`lagfsi.validation.fluid.surge_front`: the largest x among particles with a neighbour
within 2h, plus dx/2), measured from the column's left face; a is the column's width as
built (34 particles of 0.03 m make 1.02 m), T = t sqrt(2 g / a). lagfsi's side is its
validation run (:func:`lagfsi.validation.fluid.dambreak_run`) at the same a / dx, with its
defaults and with PySPH's method choices (:data:`LAGFSI`). All are read at the data's T <= 3,
and their RMS relative error is the validation's measure.
"""

from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import tempfile

import numpy as np

from lagfsi.fluid.options import FluidOptions
from lagfsi.validation.dambreak import MARTIN_MOYCE_T, MARTIN_MOYCE_Z, dambreak_run, surge_front
from lagfsi.validation.fluid import G

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from peers import LAUNCH  # noqa: E402  (the dam_break_2d launcher with h, m at --dx)

# the example's own post-processing plots with matplotlib, which the PySPH venv lacks
LAUNCH_NO_PLOT = LAUNCH.replace(
    "sys.argv[0] = spec.origin",
    'src = src.replace("app.post_process(app.info_filename)", "")\nsys.argv[0] = spec.origin',
)

T_END = 0.75  # s: T = 3.3 for the 1.02 m column
EARLY = MARTIN_MOYCE_T <= 3.0

#: Run in the PySPH environment: every output file's time and fluid positions, to one .npz.
READER = """
import glob, sys, numpy as np
from pysph.solver.utils import load
out, dest = sys.argv[1], sys.argv[2]
files = sorted(glob.glob(out + "/*.npz"), key=lambda f: int(f.rsplit("_", 1)[1].split(".")[0]))
frames = {}
for k, f in enumerate(files):
    d = load(f)
    fl = d["arrays"]["fluid"]
    frames[f"t{k}"] = np.array(d["solver_data"]["t"])
    frames[f"x{k}"] = np.column_stack([fl.get("x"), fl.get("y")])
np.savez(dest, n=len(files), **frames)
"""


#: lagfsi's validation run, and the same with PySPH's choices: alpha = 0.1, h = 1.3 dx, and the
#: artificial viscosity also acting with the wall particles at their own velocity (PySPH's
#: boundary particles enter the momentum equation's viscous term; lagfsi's "no_slip").
LAGFSI = {
    "lagfsi validate dambreak (its defaults)": FluidOptions(),
    "lagfsi, alpha = 0.1, h = 1.3 dx, no-slip walls": FluidOptions(
        alpha=0.1, h_dx=1.3, wall_viscosity="no_slip"
    ),
}


def pysph_front(venv: str, dx: float) -> tuple[np.ndarray, np.ndarray, float]:
    """Run PySPH's dam_break_2d at spacing ``dx`` [m]; return (T, Z, a [m]) of its front."""
    py = os.path.join(venv, "bin", "python")
    with tempfile.TemporaryDirectory(prefix="pysph-front-") as tmp:
        out = os.path.join(tmp, "out")
        env = dict(os.environ, OMP_NUM_THREADS="2")
        subprocess.run(
            [py, "-c", LAUNCH_NO_PLOT, "pysph.examples.dam_break_2d", "--openmp", "--dx", str(dx),
             "--tf", str(T_END), "--pfreq", "100", "-d", out],
            env=env, capture_output=True, text=True, check=True,
        )  # fmt: skip
        dest = os.path.join(tmp, "frames.npz")
        subprocess.run([py, "-c", READER, out, dest], check=True, capture_output=True)
        frames = np.load(dest)
        xs = [frames[f"x{k}"] for k in range(int(frames["n"]))]
        ts = np.array([float(frames[f"t{k}"]) for k in range(int(frames["n"]))])
    x0 = xs[0][:, 0]
    face = x0.min() - 0.5 * dx
    a = x0.max() + 0.5 * dx - face
    h = 1.3 * dx
    Z = np.array([(surge_front(x, h) + 0.5 * dx - face) / a for x in xs])
    return ts * math.sqrt(2 * G / a), Z, a


def rms_early(Z_at: np.ndarray) -> float:
    rel = Z_at / MARTIN_MOYCE_Z[EARLY] - 1.0
    return float(np.sqrt(np.mean(rel**2)))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--pysph", required=True, help="virtual environment with pysph installed")
    ap.add_argument("--dx", type=float, nargs="+", default=[0.03, 0.02], help="PySPH dx [m]")
    args = ap.parse_args()
    cols = " | ".join(f"Z({T})" for T in MARTIN_MOYCE_T[EARLY])
    rows = [f"| code | a/dx | {cols} | RMS, T <= 3 |", "|---" * (3 + EARLY.sum()) + "|"]
    rows.append(f"| Martin & Moyce 1952 | – | {' | '.join(map(str, MARTIN_MOYCE_Z[EARLY]))} | – |")
    for dx in args.dx:
        T, Z, a = pysph_front(args.pysph, dx)
        z = np.interp(MARTIN_MOYCE_T[EARLY], T, Z)
        n = round(a / dx)
        rows.append(f"| PySPH dam_break_2d (WCSPH) | {n} | "
                    f"{' | '.join(f'{v:.3f}' for v in z)} | {100 * rms_early(z):.1f} % |")  # fmt: skip
        print(rows[-1], file=sys.stderr, flush=True)
        for label, options in LAGFSI.items():
            r = dambreak_run(n=n, T_end=3.0, tank_length=4.0, options=options)
            rows.append(f"| {label} | {n} | {' | '.join(f'{v:.3f}' for v in r['Z'])} | "
                        f"{100 * rms_early(r['Z']):.1f} % |")  # fmt: skip
            print(rows[-1], file=sys.stderr, flush=True)
    print("\n".join(rows))


if __name__ == "__main__":
    main()
