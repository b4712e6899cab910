"""Real signals to a real `lagfsi run`: every run type (solid dynamic, solid static, fluid,
coupled) stops within about a second of SIGINT or SIGTERM, writes its checkpoint, a frame and
its summary, and exits non-zero; a signal while the run is still being set up stops it too,
with a summary and without a traceback."""

from __future__ import annotations

import copy
import ctypes
import json
import os
import signal
import subprocess
import sys
import time

import pytest

from lagfsi.validation.cases import data as builtin_case_dict
from tests.helpers import to_toml

#: Seconds from the signal to the process's exit that the test accepts (a step of these cases
#: takes milliseconds; the rest is writing the checkpoint, a frame and the summary).
STOP_WITHIN_S = 3.0


def long_cases() -> dict[str, dict]:
    """One long run of each type (far longer than the test waits)."""
    solid = copy.deepcopy(builtin_case_dict("cantilever"))
    solid["simulation"]["steps"] = 10_000_000
    solid["output"].update(every=100_000, checkpoint_every=0)
    static = copy.deepcopy(builtin_case_dict("cantilever"))  # bending: a slow relaxation
    static["simulation"] = {"dim": 2, "dx": 0.00125, "mode": "static", "tol": 1e-14,
                            "max_iter": 100_000_000, "solver": "relaxation"}  # fmt: skip
    static["bodies"][0]["shape"]["counts"] = [160, 16]
    static["output"] = {"reactions": ["clamp"]}
    fluid = copy.deepcopy(builtin_case_dict("dambreak"))
    fluid["simulation"]["dx"] = 0.01
    fluid["simulation"]["end_time"] = 1000.0
    fluid["output"] = {"every": 100_000}
    fsi = copy.deepcopy(builtin_case_dict("vessel"))
    fsi["simulation"]["steps"] = 10_000_000
    fsi["output"] = {"every": 100_000}
    return {"solid": solid, "static": static, "fluid": fluid, "fsi": fsi}


CASES = long_cases()


def _start(tmp_path, name: str, env: dict | None = None):
    path = tmp_path / f"{name}.toml"
    path.write_text(to_toml(CASES[name]))
    out = tmp_path / f"out_{name}"
    proc = subprocess.Popen(
        [sys.executable, "-m", "lagfsi.cli", "run", str(path), "--out", str(out), "--quiet"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=None if env is None else {**os.environ, **env},
    )
    return proc, out


def _wait_for(path, text: str, proc, timeout: float = 120.0) -> None:
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < timeout:
        if path.exists() and text in path.read_text():
            return
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.05)
    raise AssertionError(f"{text!r} never appeared in {path}")


def _stop(proc, signum) -> float:
    t0 = time.perf_counter()
    proc.send_signal(signum)
    proc.wait(timeout=60)
    return time.perf_counter() - t0


@pytest.mark.parametrize("name, signum", [("solid", signal.SIGTERM), ("static", signal.SIGINT),
                                          ("fluid", signal.SIGTERM), ("fsi", signal.SIGINT)])  # fmt: skip
def test_a_signal_stops_every_run_type_with_its_outputs(tmp_path, name, signum):
    proc, out = _start(tmp_path, name)
    _wait_for(out / "run.log", "first step done", proc)
    time.sleep(0.3)  # well into the stepping
    took = _stop(proc, signum)
    stderr = proc.stderr.read()
    assert proc.returncode == 130, stderr
    assert took < STOP_WITHIN_S, f"{name} took {took:.2f} s to stop"
    assert "Traceback" not in stderr and "checkpoint" in stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "interrupted" and summary["step"] > 0
    assert (out / "checkpoint.npz").exists()
    frames = sorted(p.name for p in out.glob("*.vtu"))
    assert any(f"{summary['step']:08d}" in f for f in frames), frames  # the state it stopped at
    assert "interrupted at step" in (out / "run.log").read_text()


@pytest.mark.parametrize("cold, delay", [(False, 0.0), (True, 0.0), (True, 1.0)])
def test_a_signal_while_the_run_is_set_up_stops_it_cleanly(tmp_path, cold, delay):
    """Cold: an empty numba cache, so the signal comes while the kernels compile (where a
    raise can land in a callback from LLVM that swallows it)."""
    env = {"NUMBA_CACHE_DIR": str(tmp_path / "numba-cache")} if cold else None
    proc, out = _start(tmp_path, "fsi", env)
    _wait_for(out / "run.log", "setting up", proc)
    time.sleep(delay)
    took = _stop(proc, signal.SIGTERM)
    stderr = proc.stderr.read()
    assert proc.returncode == 130 and "Traceback" not in stderr, stderr
    assert took < STOP_WITHIN_S
    assert json.loads((out / "summary.json").read_text())["status"] == "interrupted"
    assert "interrupted while setting up" in (out / "run.log").read_text()


def test_an_interrupt_swallowed_by_a_callback_is_raised_again():
    """A signal whose raise lands inside a callback from C (as LLVM's, while numba compiles)
    is swallowed there; the set-up must still stop, soon after."""
    from lagfsi.run.common import Interrupts

    def inside() -> None:
        os.kill(os.getpid(), signal.SIGTERM)
        for _ in range(10_000):  # the handler runs in here, and its raise goes nowhere
            pass

    callback = ctypes.CFUNCTYPE(None)(inside)
    before = signal.getsignal(signal.SIGTERM), sys.unraisablehook
    t0 = time.perf_counter()
    with pytest.raises(KeyboardInterrupt), Interrupts() as stop:
        callback()
        assert stop.pending
        time.sleep(2.0)
        pytest.fail("the swallowed interrupt was not raised again")
    assert time.perf_counter() - t0 < 1.0
    assert (signal.getsignal(signal.SIGTERM), sys.unraisablehook) == before  # restored


def test_python_m_exits_130_after_an_interrupt_raised_inside_exec(tmp_path):
    """CPython 3.11 ends `python -m` by SIGINT once a KeyboardInterrupt was raised in exec'd
    code, even a caught one; the command line's interrupted exit must still be 130."""
    (tmp_path / "caught.py").write_text(
        "try:\n    exec('raise KeyboardInterrupt')\nexcept KeyboardInterrupt:\n    pass\n"
        "from lagfsi.cli import _exit_interrupted\n_exit_interrupted()\n"
    )
    proc = subprocess.run([sys.executable, "-m", "caught"], cwd=tmp_path, capture_output=True)
    assert proc.returncode == 130, proc.stderr
