"""Coupled case files: the vessel case builds the validated set-up, bad input names its field,
and a short run writes its outputs."""

from __future__ import annotations

import copy
import json
import os

import numpy as np
import pytest

from lagfsi.case import Case
from lagfsi.errors import InputError
from lagfsi.run.common import run_case
from lagfsi.validation.cases import data as builtin_case_dict
from lagfsi.validation.vessel import ATM, build_vessel


def vessel_dict() -> dict:
    return copy.deepcopy(builtin_case_dict("vessel"))


def test_vessel_case_builds_the_validated_set_up():
    case = Case.from_dict(vessel_dict())
    assert case.physics == "fsi"
    sim = case.build()
    ref = build_vessel("strain", ATM, layout="lattice")
    assert np.array_equal(sim.solid.model.X, ref.solid.model.X)
    assert np.array_equal(sim.fluid.x_init, ref.fluid.x_init)
    assert np.allclose(sim.fstate.mass, ref.fstate.mass, rtol=1e-15)
    assert np.allclose(sim.fstate.p[: sim.fluid.n_fluid], ATM, rtol=1e-12)
    assert sim.substeps == ref.substeps and sim.dt == ref.dt
    assert sim.options.container is not None


@pytest.mark.parametrize(
    ("edit", "field"),
    [
        (lambda d: d.update(glue=1), "case.glue"),
        (lambda d: d["coupling"].update(method="glue"), "case.coupling.method"),
        (lambda d: d["liquid"].pop("K"), "case.liquid.K/c0"),
        (lambda d: d["bodies"][0]["shape"].update(outer=-1.0), "case.bodies[0].shape.outer"),
        (
            lambda d: d["fluid_bodies"][0].update(hydrostatic_surface=1.0),
            "case.fluid_bodies[0].pressure",
        ),
        (lambda d: d["simulation"].update(end_time=1.0), "case.simulation.end_time"),
        (lambda d: d["coupling"].update(wall_acceleration="half"), "case.coupling.wall_acc"),
    ],
)
def test_bad_input_names_the_field(edit, field):
    d = vessel_dict()
    edit(d)
    with pytest.raises(InputError, match=field.replace("[", r"\[").replace("]", r"\]")):
        Case.from_dict(d)


def test_a_short_coupled_run_writes_its_outputs(tmp_path):
    d = vessel_dict()
    d["simulation"]["steps"] = 30
    d["output"]["every"] = 10
    out = str(tmp_path / "run")
    summary = run_case(Case.from_dict(d), out, quiet=True)
    assert summary["status"] == "finished" and summary["step"] == 30
    for name in ("solid.pvd", "fluid.pvd", "series.csv", "summary.json", "run.log"):
        assert os.path.exists(os.path.join(out, name)), name
    rows = np.loadtxt(os.path.join(out, "series.csv"), delimiter=",", skiprows=1)
    assert rows.shape[0] == 4  # steps 0, 10, 20, 30
    assert np.all(np.abs(rows[:, 4:7]) < 1e-9)  # the vessel at rest keeps zero momentum
    assert rows[-1, 7] > 0  # the ring has started to move out
    assert json.load(open(os.path.join(out, "summary.json")))["physics"] == "fsi"
    with pytest.raises(InputError, match="restart"):  # not a checkpoint
        run_case(Case.from_dict(d), out, restart=os.path.join(out, "summary.json"), quiet=True)


def test_info_describes_both_steps_and_the_coupling():
    from lagfsi.run.info import describe_case

    text = describe_case(Case.from_dict(vessel_dict()))
    assert "fluid step" in text and "solid step" in text
    assert "coupling wall" in text and "container" in text and "1000 fluid steps" in text


def test_gate_case_builds_the_validated_set_up():
    from lagfsi.validation.gate import build_gate

    case = Case.from_dict(builtin_case_dict("gate"))
    sim = case.build()
    ref = build_gate()
    assert np.array_equal(sim.solid.model.X, ref.solid.model.X)
    assert np.array_equal(sim.solid.free, ref.solid.free)  # the same clamp
    assert sim.solid.model.options == ref.solid.model.options  # the same damping
    assert np.allclose(sim.solid.model.body_accel, ref.solid.model.body_accel)
    assert np.array_equal(sim.fluid.x_init, ref.fluid.x_init)
    assert np.array_equal(sim.fluid.wall_x, ref.fluid.wall_x)
    assert np.allclose(sim.fluid.rho_init, ref.fluid.rho_init, rtol=1e-14)
    assert sim.fluid.options == ref.fluid.options
    assert sim.options.wall_acceleration == "none" and sim.dt == ref.dt


def test_probes_follow_solid_particles(tmp_path):
    d = vessel_dict()
    d["simulation"]["steps"] = 10
    d["output"]["probes"] = [{"name": "top", "point": [0.0, 0.5]}]
    out = str(tmp_path / "run")
    summary = run_case(Case.from_dict(d), out, quiet=True)
    assert "top_uy_m" in summary["final"]
    d["output"]["probes"] = [{"name": "bad", "point": [0.0, 0.5, 0.0]}]
    with pytest.raises(InputError, match=r"case.output.probes\[0\].point"):
        run_case(Case.from_dict(d), str(tmp_path / "bad"), quiet=True)
