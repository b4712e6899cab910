"""Fluid case files: every built-in one builds, the schema refuses bad input naming the field,
the case files give the same model as the Python API, `lagfsi run` writes a ParaView series that
the vtk library reads back, `lagfsi info` describes a fluid case."""

import numpy as np
import pytest

from lagfsi.case import Case, SolidCase
from lagfsi.case.fluid import FluidCase
from lagfsi.core.geometry import Box
from lagfsi.errors import InputError
from lagfsi.fluid.builder import FluidBuilder
from lagfsi.fluid.liquid import Fluid
from lagfsi.fluid.options import FluidOptions
from lagfsi.validation.cases import CASES_DIR
from lagfsi.validation.cases import data as builtin_case_dict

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


def test_the_fluid_table_is_the_fluid_options():
    """One declaration per option: the [fluid] table is read into FluidOptions itself."""
    d = builtin_case_dict("dambreak")
    d["fluid"] = {}
    assert Case.from_dict(d).spec.fluid == FluidOptions()
    d["fluid"] = {"alpha": 0.1, "wall_guard": False}
    assert Case.from_dict(d).spec.fluid == FluidOptions(alpha=0.1, wall_guard=False)


def test_solid_case_may_say_physics_solid():
    d = builtin_case_dict("tension")
    d["simulation"]["physics"] = "solid"
    assert type(Case.from_dict(d)) is SolidCase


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
        (("liquid", "K"), 2.15e9, "case.liquid.K/c0"),  # both K and c0
        (("liquid", "c0"), -1.0, "case.liquid.c0"),
        (("liquid", "eos"), "ideal_gas", "case.liquid.eos"),
        (("simulation", "dx"), "fine", "case.simulation.dx"),
        (("simulation", "physics"), "plasma", "case.simulation.physics"),
        (("simulation", "end_time"), None, "case.simulation.end_time"),  # nor steps
        (("simulation", "damping"), 5.0, "case.simulation.damping_time"),  # none given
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
        (("output", "every_time"), 0.1, "case.output.every_time"),  # with every below
        (("output", "checkpoint_every"), -1, "case.output.checkpoint_every"),
    ],
)  # fmt: skip
def test_bad_input_names_the_field(path, value, field):
    d = _edit(path, value)
    if field == "case.output.every_time":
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
