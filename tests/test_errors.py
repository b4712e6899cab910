"""Bad input gets a clear error naming the field, the value and what is allowed."""

import math

import numpy as np
import pytest

import lagfsi as lf
from tests.helpers import STEELISH


@pytest.mark.parametrize(
    "field,kwargs",
    [
        ("nu", dict(E=1e9, nu=0.5, rho=1000)),
        ("nu", dict(E=1e9, nu=-1.0, rho=1000)),
        ("nu", dict(E=1e9, nu=0.7, rho=1000)),
        ("nu", dict(E=1e9, nu=math.nan, rho=1000)),
        ("nu", dict(E=1e9, nu="0.3", rho=1000)),
        ("E", dict(E=0.0, nu=0.3, rho=1000)),
        ("E", dict(E=-2e9, nu=0.3, rho=1000)),
        ("E", dict(E=math.inf, nu=0.3, rho=1000)),
        ("rho", dict(E=1e9, nu=0.3, rho=0.0)),
        ("rho", dict(E=1e9, nu=0.3, rho=-5.0)),
    ],
)
def test_bad_material(field, kwargs):
    with pytest.raises(lf.InputError) as exc:
        lf.ElasticSolid(**kwargs)
    assert exc.value.field.endswith(field)
    assert "expected" in str(exc.value)


@pytest.mark.parametrize("dx", [0.0, -0.01, math.nan, math.inf])
def test_bad_dx(dx):
    with pytest.raises(lf.InputError, match="dx"):
        lf.ModelBuilder(3, dx)


def test_bad_dim_and_plane():
    with pytest.raises(lf.InputError, match="dim"):
        lf.ModelBuilder(4, 0.01)
    with pytest.raises(lf.InputError, match="plane"):
        lf.ModelBuilder(2, 0.01, plane="axisymmetric")
    with pytest.raises(lf.InputError, match="thickness"):
        lf.ModelBuilder(2, 0.01, thickness=0.0)


def test_body_with_no_particles():
    b = lf.ModelBuilder(2, 0.1)
    with pytest.raises(lf.InputError, match="at least one particle"):
        b.add_body("speck", lf.Disk((0.0, 0.0), 0.01), STEELISH)
    with pytest.raises(lf.InputError, match="at least one particle"):
        b.add_points("empty", np.zeros((0, 2)), STEELISH)
    with pytest.raises(lf.InputError, match="bodies"):
        b.build()


def test_region_selecting_nothing():
    b = lf.ModelBuilder(3, 0.01)
    b.add_box("bar", (3, 3, 3), STEELISH)
    b.add(lf.fixed(lf.box_region("nowhere", (1.0, 1.0, 1.0), (2.0, 2.0, 2.0)), 3))
    with pytest.raises(lf.InputError, match="nowhere"):
        b.build()


def test_body_one_particle_thick_is_refused():
    b = lf.ModelBuilder(3, 0.01)
    b.add_box("sheet", (4, 4, 1), STEELISH)
    with pytest.raises(lf.InputError, match="2 particles thick"):
        b.build()


def test_overlapping_bodies_are_refused():
    b = lf.ModelBuilder(2, 0.01)
    b.add_box("a", (3, 3), STEELISH)
    b.add_box("b", (3, 3), STEELISH, origin=(0.01, 0.0))
    with pytest.raises(lf.InputError, match="overlap"):
        b.build()


def test_two_conditions_on_one_component_are_refused():
    b = lf.ModelBuilder(2, 0.01)
    b.add_box("a", (4, 4), STEELISH)
    face = lf.face_region("left", 0, "min", 1, 0.01)
    b.add(lf.fixed(face, 2)).add(lf.roller(face, 0, 2, value=1e-6))
    with pytest.raises(lf.InputError, match="at most one condition"):
        b.build()


def test_bad_condition_values():
    b = lf.ModelBuilder(2, 0.01)
    b.add_box("a", (4, 4), STEELISH)
    b.add(lf.Displacement(lf.face_region("left", 0, "min", 1, 0.01), (math.nan, None)))
    with pytest.raises(lf.InputError, match="displacement"):
        b.build()
    b.conditions.clear()
    b.add(lf.Displacement(lf.face_region("left", 0, "min", 1, 0.01), (0.0,)))
    with pytest.raises(lf.InputError, match="2 components"):
        b.build()


def test_bad_solid_options():
    with pytest.raises(lf.InputError, match="solid.model"):
        lf.SolidOptions(model="spring")
    with pytest.raises(lf.InputError, match="horizon"):
        lf.SolidOptions(horizon_dx=0.9)
    with pytest.raises(lf.InputError, match="hourglass"):
        lf.SolidOptions(hourglass=-1.0)


def test_time_step_above_stable_is_refused():
    b = lf.ModelBuilder(2, 0.01)
    b.add_box("a", (4, 4), STEELISH)
    m = b.build()
    stable = lf.Simulation(m, log=None).dt
    with pytest.raises(lf.InputError, match="stable step"):
        lf.Simulation(m, dt=10 * stable, log=None)
    with pytest.raises(lf.InputError, match="dt"):
        lf.Simulation(m, dt=-1.0, log=None)
    with pytest.raises(lf.InputError, match="safety"):
        lf.Simulation(m, safety=2.0, log=None)


def test_pair_bond_model_warns_that_it_pins_nu():
    b = lf.ModelBuilder(3, 0.01)
    b.add_box("a", (3, 3, 3), STEELISH)
    with pytest.warns(UserWarning, match="pins Poisson's ratio to 0.25"):
        b.build(lf.SolidOptions(model="pair_bond"))
