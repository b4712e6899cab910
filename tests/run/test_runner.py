"""Running case files: ParaView output read back independently, restarts bit for bit, Ctrl-C,
progress and log, the run summary, `lagfsi info` and the validation report."""

import copy
import json
import re
import signal
import tomllib
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from click.testing import CliRunner

from lagfsi.case import Case
from lagfsi.cli import main
from lagfsi.errors import InputError
from lagfsi.io import atomic_path, checkpoint
from lagfsi.run.common import run_case
from lagfsi.solid import simulation as solid_sim
from lagfsi.solid.integrate import verlet_step
from lagfsi.solid.simulation import Simulation
from lagfsi.validation.cases import CASES_DIR
from tests.helpers import read_vtu as _read_vtu

BASE = tomllib.loads((CASES_DIR / "cantilever.toml").read_text())


def _case(steps, every=0, checkpoint_every=0):
    d = copy.deepcopy(BASE)
    d["simulation"]["steps"] = steps
    d["output"].update(every=every, checkpoint_every=checkpoint_every)
    return Case.from_dict(d)


def test_vtk_series_reads_back_with_the_vtk_library(tmp_path):
    case = _case(300, every=100)
    run_case(case, str(tmp_path), quiet=True)
    ref = Simulation(case.build(), log=None)
    ref.run(steps=300)
    n, fields = _read_vtu(tmp_path / "particles_00000300.vtu")
    assert n == ref.model.n
    assert np.array_equal(fields["displacement"][:, :2], ref.state.u)
    assert fields["stress"].shape == (n, 9) and np.all(np.isfinite(fields["von_mises"]))
    entries = ET.parse(tmp_path / "particles.pvd").getroot().findall(".//DataSet")
    assert [e.get("file") for e in entries] == [
        f"particles_{k:08d}.vtu" for k in (0, 100, 200, 300)
    ]
    times = [float(e.get("timestep")) for e in entries]
    assert times == sorted(times) and times[-1] == pytest.approx(ref.state.t)
    rows = (tmp_path / "series.csv").read_text().splitlines()
    assert rows[0].startswith("step,time_s,reaction_clamp_x_N") and len(rows) == 5
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["status"] == "finished" and summary["step"] == 300


def test_restart_is_bit_identical_to_an_uninterrupted_run(tmp_path):
    whole = tmp_path / "whole"
    run_case(_case(400), str(whole), quiet=True)
    half = tmp_path / "half"
    run_case(_case(200, checkpoint_every=200), str(half), quiet=True)
    resumed = tmp_path / "resumed"
    run_case(_case(400), str(resumed), restart=str(half / "checkpoint.npz"), quiet=True)
    _, a = _read_vtu(whole / "particles_00000400.vtu")
    _, b = _read_vtu(resumed / "particles_00000400.vtu")
    for key in ("displacement", "velocity", "force"):
        assert np.array_equal(a[key], b[key]), key


def test_ctrl_c_writes_a_checkpoint_that_resumes_exactly(tmp_path, monkeypatch):
    whole = tmp_path / "whole"
    run_case(_case(300, every=100), str(whole), quiet=True)
    real_step = verlet_step

    def signalled(model, state, *a, **k):
        if state.step == 150:
            signal.raise_signal(signal.SIGINT)  # arrives mid-step: the run stops after it
        return real_step(model, state, *a, **k)

    monkeypatch.setattr(solid_sim, "verlet_step", signalled)
    out = tmp_path / "cut"
    with pytest.raises(KeyboardInterrupt):
        run_case(_case(300, every=100), str(out), quiet=True)
    monkeypatch.setattr(solid_sim, "verlet_step", real_step)
    assert json.loads((out / "summary.json").read_text())["status"] == "interrupted"
    assert int(checkpoint.load(str(out / "checkpoint.npz"), "solid")[0]["scalar.step"]) == 151
    run_case(_case(300, every=100), str(out), restart=str(out / "checkpoint.npz"), quiet=True)
    _, a = _read_vtu(whole / "particles_00000300.vtu")
    _, b = _read_vtu(out / "particles_00000300.vtu")
    assert np.array_equal(a["displacement"], b["displacement"])
    # the continued run kept the frames and series rows written before the interruption, and
    # the frame and row of the state it stopped at
    files = [e.get("file") for e in ET.parse(out / "particles.pvd").getroot().iter("DataSet")]
    assert files == [f"particles_{k:08d}.vtu" for k in (0, 100, 151, 200, 300)]
    rows = (out / "series.csv").read_text().splitlines()
    ref = (whole / "series.csv").read_text().splitlines()
    assert [r.split(",")[0] for r in rows[1:]] == ["0", "100", "151", "200", "300"]
    assert [rows[k] for k in (0, 1, 2, 4, 5)] == ref


def test_atomic_write_keeps_the_old_file_on_failure(tmp_path):
    target = tmp_path / "f.txt"
    target.write_text("old")
    with pytest.raises(RuntimeError), atomic_path(str(target)) as tmp:
        with open(tmp, "w") as fh:
            fh.write("half-written")
        raise RuntimeError("killed")
    assert target.read_text() == "old"
    assert list(tmp_path.iterdir()) == [target]


def test_cli_run_quiet_logs_progress_to_file(tmp_path):
    res = CliRunner().invoke(
        main, ["run", str(CASES_DIR / "shear.toml"), "--out", str(tmp_path), "--quiet"]
    )
    assert res.exit_code == 0, res.output
    assert "static solve" not in res.output
    log = (tmp_path / "run.log").read_text()
    assert "stable dt" in log and re.search(r"static solve \((Newton|relaxation)\): converged", log)


def test_unwritable_output_folder_is_a_clear_error(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    res = CliRunner().invoke(
        main, ["run", str(CASES_DIR / "shear.toml"), "--out", str(blocker / "sub")]
    )
    assert res.exit_code != 0 and "output folder" in res.output


def test_info_prints_counts_steps_memory_and_methods():
    res = CliRunner().invoke(main, ["info", str(CASES_DIR / "cantilever.toml")])
    assert res.exit_code == 0, res.output
    for text in (
        "160 particles",
        "dt =",
        "12000 steps",
        "estimated run time",
        "MiB",
        "correspondence",
    ):
        assert text in res.output


def test_validate_report_writes_markdown(tmp_path):
    res = CliRunner().invoke(main, ["validate", "shear", "--report", str(tmp_path)])
    assert res.exit_code == 0, res.output
    md = (tmp_path / "report.md").read_text()
    assert "| shear | tau |" in md and "paper.tau" in md


def test_output_files_respect_the_umask(tmp_path):
    import os

    from lagfsi.io.atomic import UMASK, write_text_atomic

    target = tmp_path / "f.txt"
    write_text_atomic(str(target), "x")
    assert os.stat(target).st_mode & 0o777 == 0o666 & ~UMASK


def test_a_restart_refuses_a_checkpoint_of_a_changed_case_naming_the_keys(tmp_path):
    """E x 10 used to restart with the old time step and stop as 'gone unstable'; now the
    changed keys are named. The run length and the output cadence may change."""
    half = tmp_path / "half"
    run_case(_case(200, checkpoint_every=200), str(half), quiet=True)
    stiffer = copy.deepcopy(BASE)
    stiffer["simulation"]["steps"] = 400
    stiffer["materials"]["steel"]["E"] *= 10
    stiffer["conditions"][1]["traction"] = [0.0, -1.0e6]
    with pytest.raises(InputError) as exc:
        run_case(Case.from_dict(stiffer), str(tmp_path / "x"), restart=str(half / "checkpoint.npz"),
                 quiet=True)  # fmt: skip
    assert exc.value.field == "restart"
    assert "materials.steel.E" in str(exc.value) and "conditions.1.traction.1" in str(exc.value)
    # longer, with another frame cadence: allowed, and logged
    out = tmp_path / "longer"
    run_case(_case(400, every=50), str(out), restart=str(half / "checkpoint.npz"), quiet=True)
    log = (out / "run.log").read_text()
    assert "restart: simulation.steps = 200 -> 400" in log and "output.every" in log


def test_a_checkpoint_with_another_time_step_is_refused(tmp_path):
    from lagfsi.errors import InputError as Err

    sim = Simulation(Case.from_dict(BASE).build(), log=None)
    data = sim.checkpoint()
    other = Simulation(Case.from_dict(BASE).build(), safety=0.2, log=None)
    with pytest.raises(Err, match="time step"):
        other.restore(data)


def test_the_set_up_and_compile_are_said_and_timed_apart(tmp_path):
    summary = run_case(_case(100), str(tmp_path), quiet=True)
    log = (tmp_path / "run.log").read_text()
    assert "the kernels compile on the first run" in log and "set up in" in log
    assert "first step done in" in log and "set-up and compile" in log
    assert summary["setup_s"] > 0 and summary["wall_time_s"] > 0


def test_a_folder_with_another_run_is_refused_unless_overwritten(tmp_path):
    out = tmp_path / "run"
    run_case(_case(300, every=10), str(out), quiet=True)
    assert len(list(out.glob("*.vtu"))) == 31
    with pytest.raises(InputError) as exc:
        run_case(_case(20, every=10), str(out), quiet=True)
    assert exc.value.field == "output folder" and "--overwrite" in str(exc.value)
    res = CliRunner().invoke(main, ["run", str(CASES_DIR / "shear.toml"), "--out", str(out)])
    assert res.exit_code != 0 and "--overwrite" in res.output
    run_case(_case(20, every=10), str(out), quiet=True, overwrite=True)
    assert sorted(p.name for p in out.glob("*.vtu")) == [
        f"particles_{k:08d}.vtu" for k in (0, 10, 20)
    ]  # no stale frame of the earlier run


def test_a_restart_removes_stale_frames_and_temporary_files(tmp_path):
    out = tmp_path / "run"
    run_case(_case(300, every=100, checkpoint_every=200), str(out), quiet=True)
    (out / ".tmp-abc123.vtu").write_text("a write killed by SIGKILL")
    # continue from step 200 to 250: the earlier run's frame 300 is past the checkpoint
    run_case(_case(250, every=100), str(out), restart=str(out / "checkpoint.npz"), quiet=True)
    assert not list(out.glob(".tmp-*"))
    assert sorted(p.name for p in out.glob("*.vtu")) == [
        f"particles_{k:08d}.vtu" for k in (0, 100, 200, 250)
    ]


def test_a_probe_far_from_every_particle_is_refused(tmp_path):
    d = copy.deepcopy(BASE)
    d["output"]["probes"] = [{"name": "lost", "point": [5.0, 0.0]}]  # 5 m from the beam
    with pytest.raises(InputError) as exc:
        run_case(Case.from_dict(d), str(tmp_path), quiet=True)
    assert exc.value.field == "case.output.probes[0].point" and "m away" in str(exc.value)
