"""Fluid case files: every built-in one builds, the schema refuses bad input naming the field,
the case files give the same model as the Python API, `lagfsi run` writes a ParaView series that
the vtk library reads back, `lagfsi info` describes a fluid case."""

import copy
import json
import math
import signal
import tomllib
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from click.testing import CliRunner

from lagfsi.case.fluid import FluidCase, MethodSpec
from lagfsi.case.solid import CASES_DIR, Case, builtin_case_dict
from lagfsi.cli import main
from lagfsi.core.geometry import Box
from lagfsi.errors import InputError
from lagfsi.fluid import simulation as fluid_sim
from lagfsi.fluid.liquid import Fluid
from lagfsi.fluid.model import FluidBuilder
from lagfsi.fluid.options import FluidOptions
from lagfsi.fluid.simulation import FluidSimulation
from lagfsi.io import fluid_checkpoint
from lagfsi.run.common import run_case
from tests.helpers import read_vtu as _read_vtu

FLUID_CASES = ("hydrostatic", "dambreak", "poiseuille")
G = 9.81


@pytest.mark.parametrize("name", FLUID_CASES)
def test_every_fluid_case_file_builds(name):
    case = Case.load(CASES_DIR / f"{name}.toml")
    assert isinstance(case, FluidCase) and case.physics == "fluid"
    model = case.build()
    # the fluid body is a box on the dx lattice: its particle count follows from its size
    shape = case.spec.fluid_bodies[0].shape
    size = np.subtract(shape.upper, shape.lower) / case.spec.simulation.dx
    assert model.n_fluid == int(np.prod(np.round(size)))
    assert model.n_wall > 0 and model.fluid.c0 == case.spec.liquid.c0


def test_method_defaults_are_the_fluid_options_defaults():
    assert FluidOptions(**MethodSpec().model_dump()) == FluidOptions()


def test_solid_case_may_say_physics_solid():
    d = builtin_case_dict("tension")
    d["simulation"]["physics"] = "solid"
    assert type(Case.from_dict(d)) is Case


def _dambreak_dict(n=8, a=0.1, tank=4.0):
    d = builtin_case_dict("dambreak")
    d["simulation"]["dx"] = a / n
    d["fluid_bodies"][0]["shape"].update(upper=[a, 2 * a])
    d["fluid_bodies"][0]["hydrostatic_surface"] = 2 * a
    d["tank"]["upper"] = [tank * a, 3 * a]
    return d


def test_case_file_model_is_the_python_api_model():
    a, n, c0 = 0.1, 8, 19.809088823063014
    model = Case.from_dict(_dambreak_dict(n, a)).build()
    b = FluidBuilder(2, a / n, Fluid(rho0=1000.0, c0=c0, name="water (artificial c0)"), (0, -G))
    b.add_fluid(Box((0.0, 0.0), (a, 2 * a)), pressure=lambda X: 1000.0 * G * (2 * a - X[:, 1]))
    b.add_tank((0.0, 0.0), (4 * a, 3 * a))
    ref = b.build(FluidOptions())
    for key, value in vars(ref).items():
        if isinstance(value, np.ndarray):
            assert np.array_equal(getattr(model, key), value), key
        elif key != "wall_shapes":
            assert getattr(model, key) == value, key


def _edit(path, value):
    d = _dambreak_dict()
    *keys, last = path
    node = d
    for k in keys:
        node = node.setdefault(k, {}) if isinstance(k, str) else node[k]
    if value is None:
        node.pop(last)
    else:
        node[last] = value
    return d


@pytest.mark.parametrize(
    "path, value, field",
    [
        (("liquid", "rho"), 1000.0, "case.liquid.rho"),
        (("liquid", "K"), 2.15e9, "case.liquid"),  # both K and c0
        (("liquid", "c0"), -1.0, "case.liquid.c0"),
        (("liquid", "eos"), "ideal_gas", "case.liquid.eos"),
        (("simulation", "dx"), "fine", "case.simulation.dx"),
        (("simulation", "physics"), "plasma", "case.simulation.physics"),
        (("simulation", "end_time"), None, "case.simulation"),  # neither end_time nor steps
        (("simulation", "damping"), 5.0, "case.simulation"),  # no damping_time
        (("simulation", "gravity"), [0.0, 0.0, -9.81], "case.simulation.gravity"),
        (("fluid", "kernel"), "gaussian", "case.fluid.kernel"),
        (("fluid", "h_dx"), 5.0, "case.fluid.h_dx"),
        (("fluid", "cfl"), 0.9, "case.fluid.cfl"),
        (("fluid_bodies", 0, "shape"), {"type": "disk", "centre": [0, 0], "radius": -1},
         "case.fluid_bodies[0].shape.radius"),
        (("fluid_bodies", 0, "shape"), {"type": "points", "file": "x.csv"},
         "case.fluid_bodies[0].shape.type"),
        (("fluid_bodies", 0, "velocity"), [1.0], "case.fluid_bodies[0].velocity"),
        (("fluid_bodies", 0, "colour"), "blue", "case.fluid_bodies[0].colour"),
        (("tank", "upper"), [-1.0, 0.3], "case.tank.upper"),
        (("tank", "layers"), 0, "case.tank.layers"),
        (("periodic", "z"), [0.0, 1.0], "case.periodic.z"),
        (("periodic", "x"), [1.0, 0.0], "case.periodic.x"),
        (("output", "every_time"), 0.1, "case.output"),  # with every below
        (("output", "checkpoint_every"), -1, "case.output.checkpoint_every"),
    ],
)  # fmt: skip
def test_bad_input_names_the_field(path, value, field):
    d = _edit(path, value)
    if field == "case.output":
        d["output"]["every"] = 10
    with pytest.raises(InputError) as exc:
        Case.from_dict(d).build()
    assert exc.value.field == field


def test_hydrostatic_start_needs_downward_gravity():
    d = _dambreak_dict()
    d["simulation"]["gravity"] = [1.0, 0.0]
    with pytest.raises(InputError) as exc:
        Case.from_dict(d).build()
    assert exc.value.field == "case.fluid_bodies[0].hydrostatic_surface"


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
    assert done["status"] == summary["status"] == "finished" and done["steps"] == 40
    assert done["fluid_particles"] == model.n_fluid and done["physics"] == "fluid"
    assert "fluid + " in (tmp_path / "run.log").read_text()


def test_cli_run_fluid_case_and_a_garbage_restart_is_a_clear_error(tmp_path):
    d = _dambreak_dict()
    d["simulation"].pop("end_time")
    d["simulation"]["steps"] = 5
    d["output"] = {"vtk": False}
    path = tmp_path / "short.toml"
    path.write_text(_toml(d))
    out = tmp_path / "out"
    res = CliRunner().invoke(main, ["run", str(path), "--out", str(out), "--quiet"])
    assert res.exit_code == 0, res.output
    assert json.loads((out / "summary.json").read_text())["steps"] == 5
    assert not list(out.glob("*.vtu"))
    fake = tmp_path / "checkpoint.npz"
    fake.write_bytes(b"")
    res = CliRunner().invoke(main, ["run", str(path), "--out", str(out), "--restart", str(fake)])
    assert res.exit_code == 1 and "restart" in res.output and "Traceback" not in res.output
    assert "checkpoint file" in res.output


def test_info_on_a_fluid_case():
    res = CliRunner().invoke(main, ["info", str(CASES_DIR / "poiseuille.toml")])
    assert res.exit_code == 0, res.output
    assert "800 fluid + 120 wall particles" in res.output
    # the viscous limit 0.125 h^2 / nu bounds the step here (h = 1.5 dx)
    h = 1.5 * 2.5e-5
    assert f"viscous {0.125 * h * h / 1e-6:.4g} s" in res.output
    assert "laminar" in res.output and "periodic along axes [0]" in res.output
    steps = math.ceil(1.0 / (0.125 * h * h / 1e-6))
    assert f"about {steps} steps" in res.output


def _toml(d) -> str:
    """A small TOML writer for the nested dicts/lists of numbers and strings used here."""

    def val(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, dict):
            return "{ " + ", ".join(f"{k} = {val(x)}" for k, x in v.items()) + " }"
        if isinstance(v, list):
            return "[" + ", ".join(val(x) for x in v) + "]"
        return repr(v)

    out = []
    for table, body in d.items():
        if isinstance(body, list):
            for item in body:
                out.append(f"[[{table}]]")
                out += [f"{k} = {val(v)}" for k, v in item.items()]
        else:
            out.append(f"[{table}]")
            out += [f"{k} = {val(v)}" for k, v in body.items()]
    text = "\n".join(out) + "\n"
    assert tomllib.loads(text) == copy.deepcopy(d)
    return text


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
    assert resumed["restarted_from"]["step"] == n // 2 and resumed["steps"] == n
    assert resumed["neighbour_rebuilds"] == whole["neighbour_rebuilds"]
    a = fluid_checkpoint.load(str(tmp_path / "whole" / "checkpoint.npz"))
    b = fluid_checkpoint.load(str(tmp_path / "resumed" / "checkpoint.npz"))
    mid = fluid_checkpoint.load(str(ck))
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
    ck = fluid_checkpoint.load(str(out / "checkpoint.npz"))
    assert int(ck["scalar.step"]) == at_step and str(ck["extra.phase"]) == phase
    resumed = run_case(case, str(out), restart=str(out / "checkpoint.npz"), quiet=True)
    assert resumed["steps"] == whole["steps"] > at_step
    assert resumed["time_s"] == whole["time_s"]
    a = _final_state(tmp_path / "whole", whole["steps"])
    b = _final_state(out, whole["steps"])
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
    with pytest.raises(KeyboardInterrupt):
        run_case(_ckpt_case(40), str(tmp_path), quiet=True)
    assert not (tmp_path / "checkpoint.npz").exists()
    assert "no checkpoint written" in (tmp_path / "run.log").read_text()
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # handlers restored


def test_fluid_restart_from_a_wrong_file_is_a_clear_input_error(tmp_path):
    from lagfsi.io import checkpoint
    from lagfsi.solid.simulation import Simulation

    solid = tmp_path / "solid.npz"
    checkpoint.save(str(solid), Simulation(Case.load(CASES_DIR / "shear.toml").build(), log=None))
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
