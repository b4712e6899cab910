"""Coupled runs through the one driver: checkpoints on a cadence, restarts that continue bit for
bit (both couplings), SIGTERM and Ctrl-C stop between steps with a checkpoint, a frame and the
summary, and the progress line with an ETA that every physics prints."""

from __future__ import annotations

import copy
import json
import signal
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from lagfsi.case import Case
from lagfsi.fsi import simulation as fsi_sim
from lagfsi.io import checkpoint
from lagfsi.run import run_case
from lagfsi.validation.cases import data as builtin_case_dict


def small_vessel(steps: int, method: str = "wall", every: int = 0, checkpoint_every: int = 0):
    """The paper's vessel with a smaller water disk (15 dx), real water at 1 atm."""
    d = copy.deepcopy(builtin_case_dict("vessel"))
    d["bodies"][0]["shape"].update(inner=0.351, outer=0.468)
    d["fluid_bodies"][0]["shape"]["radius"] = 0.351
    d["coupling"].update(method=method, container={"type": "disk", "centre": [0.0, 0.0],
                                                   "radius": 0.468})  # fmt: skip
    d["simulation"]["steps"] = steps
    d["output"] = {"every": every, "vtk": every > 0, "checkpoint_every": checkpoint_every}
    return Case.from_dict(d)


@pytest.mark.parametrize("method", ["wall", "repulsive"])
def test_coupled_restart_is_bit_identical_to_an_uninterrupted_run(tmp_path, method):
    n = 60
    run_case(small_vessel(n, method, checkpoint_every=n), str(tmp_path / "whole"), quiet=True)
    run_case(small_vessel(n // 2, method, checkpoint_every=n // 2), str(tmp_path / "half"),
             quiet=True)  # fmt: skip
    resumed = run_case(small_vessel(n, method, checkpoint_every=n), str(tmp_path / "resumed"),
                       restart=str(tmp_path / "half" / "checkpoint.npz"), quiet=True)  # fmt: skip
    assert resumed["restarted_from"]["step"] == n // 2 and resumed["step"] == n
    a = checkpoint.load(str(tmp_path / "whole" / "checkpoint.npz"), "fsi")[0]
    b = checkpoint.load(str(tmp_path / "resumed" / "checkpoint.npz"), "fsi")[0]
    mid = checkpoint.load(str(tmp_path / "half" / "checkpoint.npz"), "fsi")[0]
    assert not np.array_equal(mid["solid.state.u"], a["solid.state.u"])  # it did move on
    assert a.keys() == b.keys()
    for key in a:
        assert np.array_equal(a[key], b[key]), key


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT])
def test_a_signal_stops_a_coupled_run_with_checkpoint_frame_and_summary(
    tmp_path, monkeypatch, signum
):
    whole = tmp_path / "whole"
    run_case(small_vessel(40, every=10), str(whole), quiet=True)
    real = fsi_sim.CoupledSimulation.advance

    def signalled(self, dt, **k):
        if self.step == 24:
            signal.raise_signal(signum)  # arrives mid-step: the run stops after this step
        return real(self, dt, **k)

    monkeypatch.setattr(fsi_sim.CoupledSimulation, "advance", signalled)
    out = tmp_path / "cut"
    with pytest.raises(KeyboardInterrupt):
        run_case(small_vessel(40, every=10), str(out), quiet=True)
    monkeypatch.setattr(fsi_sim.CoupledSimulation, "advance", real)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "interrupted" and summary["step"] == 25
    assert "interrupted at step 25" in (out / "run.log").read_text()
    frames = [e.get("file") for e in ET.parse(out / "fluid.pvd").getroot().iter("DataSet")]
    assert frames[-1] == "fluid_00000025.vtu"  # the state it stopped at
    assert int(checkpoint.load(str(out / "checkpoint.npz"), "fsi")[0]["fluid.scalar.step"]) == 25
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL  # handlers restored
    # the continued run ends where the uninterrupted one does, bit for bit, and the series
    # keeps the rows written before the signal
    run_case(small_vessel(40, every=10), str(out), restart=str(out / "checkpoint.npz"),
             quiet=True)  # fmt: skip
    a = np.loadtxt(whole / "series.csv", delimiter=",", skiprows=1)
    b = np.loadtxt(out / "series.csv", delimiter=",", skiprows=1)
    assert np.array_equal(a[-1], b[-1])
    assert [r[0] for r in b] == [0, 10, 20, 25, 30, 40]


def test_every_physics_logs_one_progress_format_with_an_eta(tmp_path):
    from lagfsi.validation.cases import load

    fluid = builtin_case_dict("dambreak")
    fluid["simulation"] = {"physics": "fluid", "dim": 2, "dx": 0.02, "gravity": [0.0, -9.81],
                           "steps": 20}  # fmt: skip
    fluid["fluid_bodies"][0]["shape"]["upper"] = [0.1, 0.2]
    fluid["output"] = {"vtk": False}
    solid = copy.deepcopy(load("cantilever").data)
    solid["simulation"]["steps"] = 50
    solid["output"] = {"vtk": False}
    for name, case in (("solid", Case.from_dict(solid)), ("fluid", Case.from_dict(fluid)),
                       ("fsi", small_vessel(10))):  # fmt: skip
        out = tmp_path / name
        run_case(case, str(out), quiet=True)
        last = [ln for ln in (out / "run.log").read_text().splitlines() if " ETA " in ln][-1]
        assert " step " in f" {last} " and "t = " in last and "dt = " in last, (name, last)
        assert "ETA 0.0 s" in last, (name, last)
