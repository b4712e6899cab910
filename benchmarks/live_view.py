"""The live view's frame rate (``lagfsi run CASE --live``) with about 50 000 particles.

The paper's vessel (``vessel.toml``) refined to ``--dx`` (0.0046 m: about 50 000 fluid and
solid particles), its steel breakable (the view colours the solid by damage, the water
plain), run ``--steps`` coupled steps with the window open. Prints the particles, the window
frames drawn, the rate at which the view draws them (frames per second of drawing: what the
view can show, the target is at least 10) and the frames per second of the run's wall time
(drawing shares the time with the run's steps: the view redraws after 1/fps s, never sooner
than its last frame took). Without a display it starts Xvfb (Debian's xvfb) and draws there:
software OpenGL (Mesa's llvmpipe) on the machine's cores, the slowest case. Run:
``python benchmarks/live_view.py`` (``--dx 0.0046 --steps 300``).
"""

from __future__ import annotations

import argparse
import contextlib
import os
import shutil
import subprocess
import tempfile
import time

from lagfsi.case import Case
from lagfsi.run import ViewRequest, run_case
from lagfsi.validation.cases import data as builtin_case_dict


@contextlib.contextmanager
def display():
    """A display: the one there is, or an Xvfb started for the benchmark."""
    if os.environ.get("DISPLAY"):
        yield os.environ["DISPLAY"], "the session's display"
        return
    if shutil.which("Xvfb") is None:
        raise SystemExit("no display and no Xvfb (apt-get install xvfb)")
    r, w = os.pipe()
    proc = subprocess.Popen(["Xvfb", "-displayfd", str(w), "-screen", "0", "1280x1024x24"],
                            pass_fds=(w,), stderr=subprocess.DEVNULL)  # fmt: skip
    os.close(w)
    with os.fdopen(r) as f:
        disp = f":{f.readline().strip()}"
    os.environ["DISPLAY"] = disp
    try:
        yield disp, "Xvfb (Mesa llvmpipe, software OpenGL)"
    finally:
        proc.terminate()


def case(dx: float, steps: int) -> Case:
    d = builtin_case_dict("vessel")
    d["simulation"].update(dx=dx, steps=steps)
    d["materials"]["steel"]["fracture_energy"] = 1e12  # breakable, none breaks: damage shown
    d["output"] = {"vtk": False}
    return Case.from_dict(d)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", type=float, default=0.0046)
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--fps", type=float, default=20.0)
    args = ap.parse_args()
    with display() as (disp, kind), tempfile.TemporaryDirectory() as tmp:
        run_case(case(0.0234, 2), f"{tmp}/compile", quiet=True)  # compile (or load the cache)
        t0 = time.perf_counter()
        s = run_case(case(args.dx, args.steps), f"{tmp}/run", quiet=True,
                     view=ViewRequest(live=True, fps=args.fps))  # fmt: skip
        wall = time.perf_counter() - t0
    v = s["view"]
    n = s["fluid_particles"] + s["solid_particles"]
    print(f"display: {disp}, {kind}")
    print("| particles | steps | run wall [s] | window frames | draw rate [frames/s] | "
          "frames per wall second |")  # fmt: skip
    print("|---|---|---|---|---|---|")
    print(f"| {n} ({s['fluid_particles']} fluid + {s['solid_particles']} solid) | {s['step']} | "
          f"{wall:.1f} | {v['window_frames']} | {v['draw_rate_per_s']:.1f} | "
          f"{v['window_frames'] / s['wall_time_s']:.1f} |")  # fmt: skip


if __name__ == "__main__":
    main()
