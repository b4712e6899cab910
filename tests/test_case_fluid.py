"""Fluid case files: every built-in one builds, the schema refuses bad input naming the field,
the case files give the same model as the Python API, `lagfsi run` writes a ParaView series that
the vtk library reads back, `lagfsi info` describes a fluid case."""

import copy
import json
import math
import tomllib
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from click.testing import CliRunner

from lagfsi.case import CASES_DIR, Case, builtin_case_dict
from lagfsi.case_fluid import FluidCase, MethodSpec
from lagfsi.cli import main
from lagfsi.errors import InputError
from lagfsi.fluid import Fluid, FluidOptions
from lagfsi.fluid_sim import FluidBuilder, FluidSimulation
from lagfsi.geometry import Box
from lagfsi.runner import run_case

from .test_runner import _read_vtu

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
        (("output", "checkpoint_every"), 10, "case.output.checkpoint_every"),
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


def test_cli_run_fluid_case_and_restart_is_refused(tmp_path):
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
    assert res.exit_code == 1 and "--restart" in res.output and "Traceback" not in res.output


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
