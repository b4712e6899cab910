"""Fluid runs of the one driver (lagfsi.run): `lagfsi run` writes a ParaView series that the vtk
library reads back, `lagfsi info` describes a fluid case, restarts continue bit for bit, Ctrl-C
and SIGTERM stop between steps with a checkpoint, a wrong checkpoint is a clear error."""

import json
import math
import signal
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from click.testing import CliRunner

from lagfsi.case import Case
from lagfsi.cli import main
from lagfsi.errors import InputError
from lagfsi.fluid import FluidSimulation
from lagfsi.fluid import simulation as fluid_sim
from lagfsi.io import checkpoint
from lagfsi.run import run_case
from lagfsi.solid import Simulation
from lagfsi.validation.cases import CASES_DIR
from tests.case.test_fluid import G, _dambreak_dict
from tests.helpers import read_vtu as _read_vtu
from tests.helpers import to_toml


def _short_run(tmp_path, steps=40, every=20):
    d = _dambreak_dict()
    d["simulation"].pop("end_time")
    d["simulation"]["steps"] = steps
    d["output"] = {"every": every}
    case = Case.from_dict(d)
    summary = run_case(case, str(tmp_path), quiet=True)
    return case, summary


def test_run_writes_a_vtk_series_that_reads_back(tmp_path):
    case, summary = _short_run(tmp_path)
    model = case.build()
    entries = ET.parse(tmp_path / "particles.pvd").getroot().findall(".//DataSet")
    assert [e.get("file") for e in entries] == [f"particles_{k:08d}.vtu" for k in (0, 20, 40)]
    # the first frame: the hydrostatic start p = rho0 g (2a - y), fluid then wall particles
    n, f0 = _read_vtu(tmp_path / "particles_00000000.vtu")
    assert n == model.n_fluid + model.n_wall
    fluid = f0["kind"] == 0
    assert fluid.sum() == model.n_fluid and np.all(f0["kind"][model.n_fluid :] == 1)
    y = model.x_init[:, 1]
    assert f0["pressure"][fluid] == pytest.approx(1000.0 * G * (0.2 - y), rel=1e-9, abs=1e-9)
    # the last frame is the state of the same run made through the Python API
    ref = FluidSimulation(model, log=None)
    ref.run(steps=40)
    _, f40 = _read_vtu(tmp_path / "particles_00000040.vtu")
    expect = ref.fields()
    assert np.array_equal(f40["pressure"][fluid], expect["p"])
    assert np.array_equal(f40["velocity"][fluid, :2], expect["v"])
    assert np.array_equal(f40["density"][fluid], expect["rho"])
    assert float(entries[-1].get("timestep")) == pytest.approx(ref.state.t, rel=1e-15)
    rows = (tmp_path / "series.csv").read_text().splitlines()
    assert rows[0].startswith("step,time_s,dt_s,kinetic_energy_J,fluid_mass_kg") and len(rows) == 4
    mass = [float(r.split(",")[4]) for r in rows[1:]]
    assert mass == [model.n_fluid * 1000.0 * model.dx**2] * 3
    done = json.loads((tmp_path / "summary.json").read_text())
    assert done["status"] == summary["status"] == "finished" and done["step"] == 40
    assert done["fluid_particles"] == model.n_fluid and done["physics"] == "fluid"
    assert "fluid + " in (tmp_path / "run.log").read_text()


def test_cli_run_fluid_case_and_a_garbage_restart_is_a_clear_error(tmp_path):
    d = _dambreak_dict()
    d["simulation"].pop("end_time")
    d["simulation"]["steps"] = 5
    d["output"] = {"vtk": False}
    path = tmp_path / "short.toml"
    path.write_text(to_toml(d))
    out = tmp_path / "out"
    res = CliRunner().invoke(main, ["run", str(path), "--out", str(out), "--quiet"])
    assert res.exit_code == 0, res.output
    assert json.loads((out / "summary.json").read_text())["step"] == 5
    assert not list(out.glob("*.vtu"))
    fake = tmp_path / "checkpoint.npz"
    fake.write_bytes(b"")
    res = CliRunner().invoke(main, ["run", str(path), "--out", str(out), "--restart", str(fake)])
    assert res.exit_code == 1 and "restart" in res.output and "Traceback" not in res.output
    assert "checkpoint file" in res.output


def test_info_on_a_fluid_case():
    res = CliRunner().invoke(main, ["info", str(CASES_DIR / "poiseuille.toml")])
    assert res.exit_code == 0, res.output
    assert "800 fluid + 160 wall particles" in res.output  # tank walls 2h = 4 layers deep
    # the viscous limit 0.125 h^2 / nu bounds the step here (h = 2 dx)
    h = 2.0 * 2.5e-5
    assert f"viscous {0.125 * h * h / 1e-6:.4g} s" in res.output
    assert "laminar" in res.output and "periodic along axes [0]" in res.output
    steps = math.ceil(1.0 / (0.125 * h * h / 1e-6))
    assert f"about {steps} steps" in res.output


# -- checkpoints and restarts -------------------------------------------------------------------
def _ckpt_case(steps=None, end_time=None, checkpoint_every=0, damping=0.0, every=0):
    """The coarse dam break (8 x 16 particles): by steps, or by end_time [s] with an optional
    settling drag [1/s] until end_time / 3."""
    d = _dambreak_dict()
    d["simulation"].pop("end_time")
    if steps is not None:
        d["simulation"]["steps"] = steps
    else:
        d["simulation"]["end_time"] = end_time
    if damping:
        d["simulation"].update(damping=damping, damping_time=end_time / 3)
    d["output"] = {"every": every, "vtk": every > 0, "checkpoint_every": checkpoint_every}
    return Case.from_dict(d)


def _final_state(folder, step):
    """Fluid positions, velocities, densities, pressures of the frame at ``step``, in builder
    order, read back with the vtk library."""
    from vtk.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader

    r = vtkXMLUnstructuredGridReader()
    r.SetFileName(str(folder / f"particles_{step:08d}.vtu"))
    r.Update()
    grid = r.GetOutput()
    _, f = _read_vtu(folder / f"particles_{step:08d}.vtu")
    fluid = f["kind"] == 0
    x = vtk_to_numpy(grid.GetPoints().GetData())
    return {"x": x[fluid], "v": f["velocity"][fluid], "rho": f["density"][fluid],
            "p": f["pressure"][fluid]}  # fmt: skip


def test_fluid_restart_is_bit_identical_to_an_uninterrupted_run(tmp_path):
    n = 200  # the neighbour list is rebuilt (and the fluid re-sorted) before and after n/2
    whole = run_case(_ckpt_case(n, checkpoint_every=n), str(tmp_path / "whole"), quiet=True)
    half = run_case(_ckpt_case(n // 2, checkpoint_every=n // 2), str(tmp_path / "half"), quiet=True)
    assert (
        half["neighbour_rebuilds"] >= 2
        and whole["neighbour_rebuilds"] > half["neighbour_rebuilds"] + 2
    )
    ck = tmp_path / "half" / "checkpoint.npz"
    resumed = run_case(
        _ckpt_case(n, checkpoint_every=n), str(tmp_path / "resumed"), restart=str(ck), quiet=True
    )
    assert resumed["restarted_from"]["step"] == n // 2 and resumed["step"] == n
    assert resumed["neighbour_rebuilds"] == whole["neighbour_rebuilds"]
    a = checkpoint.load(str(tmp_path / "whole" / "checkpoint.npz"), "fluid")[0]
    b = checkpoint.load(str(tmp_path / "resumed" / "checkpoint.npz"), "fluid")[0]
    mid = checkpoint.load(str(ck), "fluid")[0]
    assert int(a["scalar.step"]) == int(b["scalar.step"]) == n
    assert not np.array_equal(mid["state.x"], a["state.x"])  # the second half did move it
    for key in ("x", "v", "rho", "p", "a", "drho", "ids"):
        assert np.array_equal(a[f"state.{key}"], b[f"state.{key}"]), key
    assert a["scalar.t"] == b["scalar.t"] and a["scalar.dt"] == b["scalar.dt"]
    # the last series rows (kinetic energy, peak speed, density and pressure ranges) agree too
    last = [
        (tmp_path / f / "series.csv").read_text().splitlines()[-1] for f in ("whole", "resumed")
    ]
    assert last[0] == last[1]


@pytest.mark.parametrize(
    "signum, at_step, phase", [(signal.SIGINT, 25, "drag"), (signal.SIGTERM, 90, "free")]
)
def test_fluid_ctrl_c_writes_a_checkpoint_that_resumes_exactly(
    tmp_path, monkeypatch, signum, at_step, phase
):
    # adaptive dt, end_time, a settling drag until end_time / 3 (about 40 steps)
    case = _ckpt_case(end_time=0.03, damping=5.0, every=1000)
    whole = run_case(case, str(tmp_path / "whole"), quiet=True)
    real_step = fluid_sim.fluid_step

    def signalled(model, state, *a, **k):
        if state.step + 1 == at_step:
            signal.raise_signal(signum)  # arrives mid-step: the run stops after this step
        return real_step(model, state, *a, **k)

    monkeypatch.setattr(fluid_sim, "fluid_step", signalled)
    out = tmp_path / "cut"
    with pytest.raises(KeyboardInterrupt):
        run_case(case, str(out), quiet=True)
    monkeypatch.setattr(fluid_sim, "fluid_step", real_step)
    assert json.loads((out / "summary.json").read_text())["status"] == "interrupted"
    ck, extra, _ = checkpoint.load(str(out / "checkpoint.npz"), "fluid")
    assert int(ck["scalar.step"]) == at_step and extra["phase"] == phase
    resumed = run_case(case, str(out), restart=str(out / "checkpoint.npz"), quiet=True)
    assert resumed["step"] == whole["step"] > at_step
    assert resumed["time_s"] == whole["time_s"]
    a = _final_state(tmp_path / "whole", whole["step"])
    b = _final_state(out, whole["step"])
    for key in ("x", "v", "rho", "p"):
        assert np.array_equal(a[key], b[key]), key


def test_fluid_second_signal_stops_at_once_without_a_checkpoint(tmp_path, monkeypatch):
    real_step = fluid_sim.fluid_step

    def twice(model, state, *a, **k):
        if state.step == 10:
            signal.raise_signal(signal.SIGINT)
            signal.raise_signal(signal.SIGINT)
        return real_step(model, state, *a, **k)

    monkeypatch.setattr(fluid_sim, "fluid_step", twice)
    before = signal.getsignal(signal.SIGINT)  # SIG_IGN where the shell started pytest in the
    with pytest.raises(KeyboardInterrupt):  # background, Python's own handler otherwise
        run_case(_ckpt_case(40), str(tmp_path), quiet=True)
    assert not (tmp_path / "checkpoint.npz").exists()
    assert "no checkpoint written" in (tmp_path / "run.log").read_text()
    assert signal.getsignal(signal.SIGINT) is before  # handlers restored


def test_fluid_restart_from_a_wrong_file_is_a_clear_input_error(tmp_path):
    solid = tmp_path / "solid.npz"
    sim = Simulation(Case.load(CASES_DIR / "shear.toml").build(), log=None)
    checkpoint.save(str(solid), "solid", sim.checkpoint())
    garbage = tmp_path / "garbage.npz"
    garbage.write_bytes(b"not a checkpoint")
    other = tmp_path / "other"  # a fluid checkpoint of another case: dx = a / 6, not a / 8
    d = _dambreak_dict(n=6)
    d["simulation"].pop("end_time")
    d["simulation"]["steps"] = 2
    d["output"] = {"vtk": False, "checkpoint_every": 2}
    run_case(Case.from_dict(d), str(other), quiet=True)
    for path, words in [
        (solid, "solid case's checkpoint"),
        (garbage, "checkpoint file"),
        (other / "checkpoint.npz", "a checkpoint of this case"),
    ]:
        with pytest.raises(InputError) as exc:
            run_case(_ckpt_case(4), str(tmp_path / "run"), restart=str(path), quiet=True)
        assert exc.value.field == "restart" and words in str(exc.value), path
    # and the solid runner refuses a fluid checkpoint
    with pytest.raises(InputError) as exc:
        run_case(Case.load(CASES_DIR / "shear.toml"), str(tmp_path / "s"),
                 restart=str(other / "checkpoint.npz"), quiet=True)  # fmt: skip
    assert exc.value.field == "restart"


def test_the_summary_is_strict_json(tmp_path):
    """The viscous step limit of an inviscid fluid is infinite: the summary writes it as null
    (strict parsers refuse Infinity)."""
    _, summary = _short_run(tmp_path, steps=2, every=0)

    def refuse(name):
        raise ValueError(f"non-standard JSON constant {name}")

    data = json.loads((tmp_path / "summary.json").read_text(), parse_constant=refuse)
    assert data["dt_limits_s"]["viscous"] is None
