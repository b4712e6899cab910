"""Blow-ups stop with a message and keep the last good state; a killed run loses nothing;
runs are deterministic, whatever the thread count."""

import copy
import json
import os
import signal
import subprocess
import sys
import textwrap
import time
import tomllib
import xml.etree.ElementTree as ET

import numba
import numpy as np
import pytest

import lagfsi as lf
from lagfsi.case import Case
from lagfsi.io import checkpoint
from lagfsi.run.common import run_case
from lagfsi.validation.cases import CASES_DIR

BASE = tomllib.loads((CASES_DIR / "cantilever.toml").read_text())


def _case(**sim):
    d = copy.deepcopy(BASE)
    d["simulation"].update(sim)
    d["output"].update(every=20, checkpoint_every=0)
    return d


def test_blow_up_writes_the_last_good_state_as_checkpoint_and_output(tmp_path):
    d = _case(steps=400)
    d["conditions"][1]["traction"] = [0.0, -2e11]  # about E: the tip is flung away
    with pytest.raises(lf.SimulationError) as exc:
        run_case(Case.from_dict(d), str(tmp_path), quiet=True)
    msg = str(exc.value)
    assert "particle" in msg and "t =" in msg and ("unstable" in msg or "left the domain" in msg)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["status"] == "failed" and "particle" in summary["error"]
    data = checkpoint.load(str(tmp_path / "checkpoint.npz"), "solid")[0]
    assert np.all(np.isfinite(data["state.u"])) and np.all(np.isfinite(data["state.v"]))
    assert int(data["scalar.step"]) == summary["step"] > 0
    frames = [e.get("file") for e in ET.parse(tmp_path / "particles.pvd").getroot().iter("DataSet")]
    assert frames[-1] == f"particles_{summary['step']:08d}.vtu"


def test_same_case_is_bit_identical_on_repeat_and_with_one_or_two_threads():
    case = Case.from_dict(_case(steps=200))
    results = []
    n0 = numba.get_num_threads()
    n_many = numba.config.NUMBA_NUM_THREADS  # all numba may use (the session runs one)
    try:
        for threads in (n_many, 1, n_many):
            numba.set_num_threads(threads)
            sim = lf.Simulation(case.build(), log=None)
            sim.run(steps=200)
            results.append((sim.state.u.copy(), sim.state.v.copy()))
    finally:
        numba.set_num_threads(n0)
    for u, v in results[1:]:
        assert np.array_equal(u, results[0][0]) and np.array_equal(v, results[0][1])


KILL_SCRIPT = textwrap.dedent("""
    import copy, sys, tomllib
    from lagfsi.case import Case
    from lagfsi.validation.cases import CASES_DIR
    from lagfsi.run import run_case
    d = tomllib.loads((CASES_DIR / "cantilever.toml").read_text())
    d["bodies"][0]["shape"]["counts"] = [160, 16]
    d["simulation"]["dx"] = 0.00125
    d["simulation"]["steps"] = 100000
    d["output"].update(every=5, checkpoint_every=5)
    run_case(Case.from_dict(d), sys.argv[1], quiet=True)
""")


def test_sigkill_during_output_leaves_the_previous_files_whole(tmp_path):
    """Kill a run that writes frames and checkpoints continuously, at several moments: every
    file left behind parses completely (the writes are atomic renames)."""
    out = tmp_path / "run"
    for delay in (0.5, 1.0, 1.5):
        proc = subprocess.Popen([sys.executable, "-c", KILL_SCRIPT, str(out)])
        # kill it while it writes: a given time after its first frame (on a busy machine its
        # start-up alone can take longer than a fixed wait), or after 60 s
        start = time.monotonic()
        while (
            time.monotonic() - start < 60
            and proc.poll() is None
            and not (out.is_dir() and any(n.endswith(".vtu") for n in os.listdir(out)))
        ):
            time.sleep(0.05)
        time.sleep(delay)
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        names = os.listdir(out)
        frames = [n for n in names if n.endswith(".vtu")]
        assert frames, "the run wrote no frame before it was killed"
        listed = [e.get("file") for e in ET.parse(out / "particles.pvd").getroot().iter("DataSet")]
        assert set(listed) <= set(frames)
        from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader

        for f in listed[-2:]:
            r = vtkXMLUnstructuredGridReader()
            r.SetFileName(str(out / f))
            r.Update()
            assert r.GetOutput().GetNumberOfPoints() == 160 * 16
        data = checkpoint.load(str(out / "checkpoint.npz"), "solid")[0]
        assert data["state.u"].shape == (160 * 16, 2)
        rows = (out / "series.csv").read_text().splitlines()
        assert all(len(r.split(",")) == len(rows[0].split(",")) for r in rows)
