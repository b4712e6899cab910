"""Sweeps on a 2-worker Dask LocalCluster: same table as one-by-one runs, failures recorded,
a killed worker's run retried, resume skips finished runs."""

import copy
import tomllib

import cloudpickle
import pytest
from click.testing import CliRunner

import tests.sweep_tasks as tasks
from lagfsi.case import Case
from lagfsi.cli import main
from lagfsi.errors import InputError
from lagfsi.run.common import run_case
from lagfsi.run.sweep import apply, combinations, parse_set, sweep
from lagfsi.validation.cases import CASES_DIR

CASE = str(CASES_DIR / "shear.toml")
SETTINGS = {"materials.steel.nu": [0.2, 0.3], "simulation.dx": [0.0234, 0.03]}
cloudpickle.register_pickle_by_value(tasks)


def test_parse_and_combine():
    assert parse_set("simulation.dx=0.01,0.005") == ("simulation.dx", [0.01, 0.005])
    assert parse_set("solid.model=pair_bond") == ("solid.model", ["pair_bond"])
    runs = combinations({"a": [1, 2], "b": ["x", "y", "z"]})
    assert len(runs) == 6 and runs[0] == {"a": 1, "b": "x"}
    assert len(combinations({"a": [1]}, rows=[{"c": 1}, {"c": 2}])) == 2
    with pytest.raises(InputError, match="KEY="):
        parse_set("simulation.dx")
    with pytest.raises(InputError, match="sweep key"):
        apply({"simulation": {}}, {"simulation.nothere.x": 1})


def test_sweep_matches_one_by_one_runs(tmp_path):
    rows = sweep(CASE, SETTINGS, out_dir=str(tmp_path / "sw"), workers=2)
    base = tomllib.loads(open(CASE).read())
    assert [r["run"] for r in rows] == [f"run_{k:04d}" for k in range(4)]
    for r, params in zip(rows, combinations(SETTINGS), strict=True):
        single = run_case(
            Case.from_dict(apply(copy.deepcopy(base), params)), str(tmp_path / r["run"]), quiet=True
        )
        assert r["status"] == single["status"] == "converged"
        assert r["reaction_top_x_N"] == single["final"]["reaction_top_x_N"]  # bit for bit
    text = (tmp_path / "sw" / "results.csv").read_text().splitlines()
    assert text[0].startswith("run,") and len(text) == 5


def test_failing_run_is_recorded_and_the_sweep_goes_on(tmp_path):
    # a grip 5 layers deep on a 3-high block overlaps the other grip: a build-time InputError
    rows = sweep(CASE, {"regions.0.depth": [1, 5]}, out_dir=str(tmp_path), workers=2)
    assert rows[0]["status"] == "converged"
    assert rows[1]["status"] == "failed" and "InputError" in rows[1]["error"]


def test_killed_worker_is_retried_and_resume_skips_finished_runs(tmp_path):
    out = str(tmp_path / "sw")
    rows = sweep(
        CASE, {"materials.steel.nu": [0.2, 0.25, 0.3]}, out_dir=out, workers=2, task=tasks.die_once
    )
    assert [r["status"] for r in rows] == ["converged"] * 3  # the killed run was retried
    seen = []
    again = sweep(
        CASE,
        {"materials.steel.nu": [0.2, 0.25, 0.3, 0.35]},
        out_dir=out,
        workers=2,
        resume=True,
        progress=seen.append,
    )
    assert "3 already complete, 1 to run" in seen[0]
    lost = [r for r in rows if r.get("lost_attempts")]
    assert len(lost) == 1 and lost[0]["materials.steel.nu"] == 0.25  # the lost attempt is recorded
    assert len(again) == 4 and all(r["status"] == "converged" for r in again)


def test_cli_sweep(tmp_path):
    res = CliRunner().invoke(
        main,
        [
            "sweep",
            CASE,
            "--set",
            "materials.steel.nu=0.2,0.3",
            "--workers",
            "2",
            "--out",
            str(tmp_path),
        ],
    )
    assert res.exit_code == 0, res.output
    assert "2 runs, 0 failed" in res.output and (tmp_path / "results.json").exists()


def test_dynamic_cases_run_in_worker_threads(tmp_path):
    """A dynamic run installs its Ctrl-C handling only in the main thread; on a Dask worker
    thread it must still run."""
    rows = sweep(
        str(CASES_DIR / "cantilever.toml"),
        {"simulation.steps": [40, 80]},
        out_dir=str(tmp_path),
        workers=2,
    )
    assert [r["status"] for r in rows] == ["finished", "finished"], rows


def test_hertz_study_runs_the_paper_sweep_and_matches_a_direct_run(tmp_path):
    """The R x d study of the paper's set-up (issue 9): 30 runs through Dask, each row equal to
    the same case run on its own."""
    from lagfsi.validation.hertz_study import INDENTATIONS, RADII, hertz_study

    res = hertz_study(out_dir=str(tmp_path))
    assert (
        res.parameters["runs"] == len(RADII) * len(INDENTATIONS) and res.parameters["failed"] == 0
    )
    assert (tmp_path / "hertz_study.png").exists() and (
        tmp_path / "hertz_study" / "results.csv"
    ).exists()
    base = tomllib.loads(open(CASES_DIR / "hertz.toml").read())
    params = {
        "rigid_bodies.0.shape.radius": 20.0,
        "rigid_bodies.0.shape.centre.1": 22.5,
        "rigid_bodies.0.motion.displacement.1": -30e-6,
    }
    single = run_case(Case.from_dict(apply(base, params)), str(tmp_path / "single"), quiet=True)
    assert res.quantities["R=20.d=30um.P"].value == single["final"]["rigid_disk_force_y_N"]


def test_resume_with_other_values_matches_runs_by_their_case_not_their_folder(tmp_path):
    """Issue: resuming with other values took run_0001 (nu = 0.25) for the new nu = 0.4 and
    dropped the other finished rows. Runs are keyed by their whole case now."""
    import csv

    out = str(tmp_path / "sw")
    sweep(CASE, {"materials.steel.nu": [0.2, 0.25, 0.3]}, out_dir=out, workers=2)
    seen = []
    again = sweep(CASE, {"materials.steel.nu": [0.2, 0.4]}, out_dir=out, workers=2,
                  resume=True, progress=seen.append)  # fmt: skip
    assert "2 runs, 1 already complete, 1 to run" in seen[0]
    assert [r["materials.steel.nu"] for r in again] == [0.2, 0.4]
    assert again[1]["run"] == "run_0003" and again[1]["status"] == "converged"
    with open(tmp_path / "sw" / "results.csv") as fh:
        table = list(csv.DictReader(fh))
    assert [float(r["materials.steel.nu"]) for r in table] == [0.2, 0.25, 0.3, 0.4]
    # the row of nu = 0.4 is its own run, not nu = 0.25's
    single = run_case(Case.from_dict(apply(tomllib.loads(open(CASE).read()),
                                           {"materials.steel.nu": 0.4})),
                      str(tmp_path / "single"), quiet=True)  # fmt: skip
    assert again[1]["reaction_top_x_N"] == single["final"]["reaction_top_x_N"]


def test_a_sweep_folder_is_not_overwritten_without_resume(tmp_path):
    out = str(tmp_path / "sw")
    sweep(CASE, {"materials.steel.nu": [0.2]}, out_dir=out, workers=1)
    with pytest.raises(InputError, match="resume"):
        sweep(CASE, {"materials.steel.nu": [0.3]}, out_dir=out, workers=1)


def test_a_retried_run_continues_from_the_checkpoint_of_its_lost_attempt(tmp_path):
    """A worker lost mid-run left a checkpoint: the retry continues from it (it used to start
    again from step 0) and its row records the lost attempt."""
    from lagfsi.run.sweep import _run_one

    base = tomllib.loads(open(CASES_DIR / "cantilever.toml").read())
    base["output"].update(every=0, checkpoint_every=100, vtk=False)
    lost = copy.deepcopy(base)
    lost["simulation"]["steps"] = 100
    run_dir = tmp_path / "run_0000"
    run_case(Case.from_dict(lost), str(run_dir), quiet=True)  # the first attempt got this far
    (run_dir / ".attempts").write_text("1")
    whole = copy.deepcopy(base)
    whole["simulation"]["steps"] = 200
    row = _run_one(whole, str(CASES_DIR), str(run_dir), {"simulation.steps": 200}, "k")
    assert row["status"] == "finished" and row["lost_attempts"] == 1
    assert row["continued_from_step"] == 100 and "checkpoint" in row["note"]
    ref = run_case(Case.from_dict(whole), str(tmp_path / "ref"), quiet=True)
    assert row["probe_tip_uy_m"] == ref["final"]["probe_tip_uy_m"]  # bit for bit


def test_ctrl_c_on_a_sweep_says_where_the_finished_runs_are(tmp_path, monkeypatch):
    import lagfsi.run as run_pkg

    def interrupted(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(run_pkg, "run_sweep", interrupted)
    res = CliRunner().invoke(main, ["sweep", CASE, "--set", "materials.steel.nu=0.2",
                                    "--out", str(tmp_path)])  # fmt: skip
    assert res.exit_code == 130 and "results.csv" in res.output and "--resume" in res.output
