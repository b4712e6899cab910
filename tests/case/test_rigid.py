"""Rigid bodies in case files (lagfsi.case_rigid): cases/hertz.toml builds as the paper's set-up,
bad rigid keys and values name their field, and `lagfsi run` solves a coarse Hertz case."""

import copy
import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

from lagfsi.case import Case
from lagfsi.cli import main
from lagfsi.errors import InputError
from lagfsi.solid.rigid import ParticleRigid, RigidDisk
from lagfsi.solid.simulation import Simulation
from lagfsi.validation.cases import CASES_DIR
from lagfsi.validation.cases import data as builtin_case_dict

HERTZ = builtin_case_dict("hertz")


def test_hertz_case_is_the_papers_set_up():
    m = Case.from_dict(HERTZ).build()
    assert m.n == 81 * 10 and m.dim == 2 and m.dx == 0.25
    assert np.allclose(np.unique(m.X[:, 0]), 0.25 * np.arange(-40, 41))  # a column on the axis
    assert np.allclose(np.unique(m.X[:, 1]), 0.25 * (np.arange(10) + 0.5))
    (disk,) = m.rigid
    assert isinstance(disk.shape, RigidDisk) and disk.bound == 2.0
    assert np.allclose(disk.x0, [0.0, 10 * 0.25 + 2.0])  # touching the top surface
    assert disk.motion.displacement == (0.0, -49e-6) and disk.contact.stiffness == 10.0


def test_particle_disk_variant():
    d = copy.deepcopy(HERTZ)
    d["rigid_bodies"][0]["shape"] = {
        "type": "particles",
        "size": 0.25,
        "semicircle": {"centre": [0.0, 4.5], "radius": 2.0, "count": 25},
    }
    (disk,) = Case.from_dict(d).build().rigid
    assert isinstance(disk.shape, ParticleRigid) and disk.members.shape == (25, 2)
    lowest = disk.x0 + disk.members[np.argmin(disk.members[:, 1])]
    assert lowest[1] - 0.125 == pytest.approx(2.5)  # its outer face on the top surface


def _bad(change, field):
    d = copy.deepcopy(HERTZ)
    change(d["rigid_bodies"][0])
    with pytest.raises(InputError) as exc:
        Case.from_dict(d).build()
    assert exc.value.field == field


@pytest.mark.parametrize(
    "change, field",
    [
        (lambda r: r["shape"].update(radius=-1.0), "case.rigid_bodies[0].shape.radius"),
        (lambda r: r["shape"].update(radius=math.nan), "case.rigid_bodies[0].shape.radius"),
        (lambda r: r["shape"].update(radios=1.0), "case.rigid_bodies[0].shape.radios"),
        (lambda r: r["shape"].update(normal=[0, 1]), "case.rigid_bodies[0].shape.normal"),
        (lambda r: r["shape"].pop("radius"), "case.rigid_bodies[0].shape.radius"),
        (lambda r: r["shape"].update(centre=[0.0, 1.0, 2.0]), "case.rigid_bodies[0].shape.centre"),
        (lambda r: r["shape"].update(type="sphere"), "case.rigid_bodies[0].shape.type"),
        (lambda r: r["shape"].update(type="cone"), "case.rigid_bodies[0].shape.type"),
        (
            lambda r: r.update(shape={"type": "box", "lower": [0, 3], "upper": [1, 2]}),
            "case.rigid_bodies[0].shape.upper",
        ),  # fmt: skip
        (
            lambda r: r.update(shape={"type": "half_space", "point": [0, 3], "normal": [0, 0]}),
            "case.rigid_bodies[0].shape.normal",
        ),  # fmt: skip
        (
            lambda r: r.update(shape={"type": "particles", "size": 0.25}),
            "case.rigid_bodies[0].shape.points",
        ),  # fmt: skip
        (
            lambda r: r["motion"].update(displacement=[0.0]),
            "case.rigid_bodies[0].motion.displacement",
        ),  # fmt: skip
        (lambda r: r["motion"].update(mass=1.0), "case.rigid_bodies[0].motion.mass"),
        (
            lambda r: r.update(motion={"type": "free", "mass": 1.0}),
            "case.rigid_bodies[0].motion.inertia",
        ),
        (lambda r: r["motion"].update(type="hover"), "case.rigid_bodies[0].motion.type"),
        (lambda r: r["motion"].update(ramp_time=-1.0), "case.rigid_bodies[0].motion.ramp_time"),
        (lambda r: r["contact"].update(stiffness=0.0), "case.rigid_bodies[0].contact.stiffness"),
        (lambda r: r["contact"].update(friction=-0.1), "case.rigid_bodies[0].contact.friction"),
        (lambda r: r["contact"].update(damping=1.0), "case.rigid_bodies[0].contact.damping"),
        (lambda r: r.update(name="plate"), "case.rigid_bodies[0] (rigid.name)"),
    ],
)
def test_bad_rigid_input_names_the_field(change, field):
    _bad(change, field)


def test_free_body_in_3d_and_cylinder_build():
    d = {
        "simulation": {"dim": 3, "dx": 0.1, "mode": "dynamic", "steps": 1},
        "materials": {"steel": {"E": 207e9, "nu": 0.3, "rho": 7800.0}},
        "bodies": [{"name": "b", "material": "steel", "shape": {"type": "box", "counts": [3, 3, 2]}}],
        "rigid_bodies": [
            {"name": "ball", "shape": {"type": "sphere", "centre": [0.15, 0.15, 0.5], "radius": 0.1},
             "motion": {"type": "free", "mass": 2.0, "inertia": [0.01, 0.01, 0.01],
                        "gravity": [0.0, 0.0, -9.81]}},
            {"name": "rod", "shape": {"type": "cylinder", "centre": [0.15, 0.15, 1.0],
                                      "radius": 0.05, "axis": [1, 0, 0], "length": 0.3}},
        ],
    }  # fmt: skip
    ball, rod = Case.from_dict(d).build().rigid
    assert ball.free and ball.mass == 2.0 and np.allclose(np.diag(ball.inertia), 0.01)
    assert not rod.free and rod.bound == pytest.approx(math.hypot(0.05, 0.15))


def test_lagfsi_run_coarse_hertz(tmp_path):
    """A coarse plate (21 x 4 particles of 1 m) under R = 2 m pressed 1 mm: the static solve
    converges, the disk carries a downward-pushing load and the fixed base reacts with it."""
    text = (CASES_DIR / "hertz.toml").read_text()
    for a, b in [
        ("\ndx = 0.25 ", "\ndx = 1.0 "),
        ("tol = 1e-5 ", "tol = 1e-6 "),
        ("counts = [81, 10], origin = [-10.125, 0.0]", "counts = [21, 4], origin = [-10.5, 0.0]"),
        ("centre = [0.0, 4.5], radius = 2.0 }", "centre = [0.0, 6.0], radius = 2.0 }"),
        ("displacement = [0.0, -49e-6]", "displacement = [0.0, -1e-3]"),
        ("point = [0.0, 2.375]", "point = [0.0, 3.5]"),
    ]:
        assert text.count(a) == 1, a
        text = text.replace(a, b)
    path = tmp_path / "hertz_coarse.toml"
    path.write_text(text)
    out = tmp_path / "out"
    r = CliRunner().invoke(main, ["run", str(path), "--out", str(out), "--quiet"])
    assert r.exit_code == 0, r.output
    summary = json.loads((out / "summary.json").read_text())
    assert summary["converged"] and summary["status"] == "converged"
    base_y = summary["final"]["reaction_base_y_N"]
    assert summary["final"]["probe_under_disk_uy_m"] < 0
    sim = Simulation(Case.load(path).build(), safety=0.8, log=None)
    assert sim.solve_static(tol=1e-6).converged
    P = sim.state.rb_force[0, 1]  # the contact force on the disk [N/m], pushing it up
    assert P > 0
    assert base_y == pytest.approx(P, rel=1e-4)  # the plate in equilibrium: base holds it up
