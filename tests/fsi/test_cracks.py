"""Water in cracks: the leak check tells a crack from a leak, water follows into an opening
crack, the coupled run logs the crack and restarts bit for bit with bonds broken.

References: the leak rule (lagfsi.fsi.coupling: a fluid particle inside the cube of a solid
particle that has all its bonds is a leak, one next to a particle that lost a bond is in a
crack), checked against a brute-force loop; Newton's third law for the momentum.
"""

from __future__ import annotations

import copy
import csv

import numpy as np
import pytest

from lagfsi.case import Case
from lagfsi.core import brute_force_csr
from lagfsi.errors import SimulationError
from lagfsi.fsi.coupling import solid_leaks
from lagfsi.io import checkpoint
from lagfsi.run import run_case
from lagfsi.validation.cases import data as builtin_case_dict

DX = 0.0234
INNER, OUTER = 0.351, 0.468  # m, 15 and 20 dx


def notched_vessel(steps: int, pressure: float = 8e6, checkpoint_every: int = 0) -> Case:
    """The paper's vessel, smaller (water radius 15 dx, wall 5 dx), its steel breakable
    (critical stretch 1e-3) with a notch through the inner 3.4 dx of the wall at angle 0,
    water at ``pressure`` [Pa]; the fluid's wall guard on the solid (violent flow at the
    crack's mouth)."""
    d = copy.deepcopy(builtin_case_dict("vessel"))
    d["bodies"][0]["shape"].update(inner=INNER, outer=OUTER)
    d["fluid_bodies"][0]["shape"]["radius"] = INNER
    d["fluid_bodies"][0]["pressure"] = pressure
    d["materials"]["steel"]["critical_stretch"] = 1e-3
    d["precracks"] = [{"points": [[0.33, 0.0], [0.43, 0.0]]}]
    d["coupling"].update(guard_solid=True, container={"type": "disk", "centre": [0.0, 0.0],
                                                      "radius": OUTER})  # fmt: skip
    d["fluid"] = {"wall_guard": True}
    d["simulation"]["steps"] = steps
    d["output"] = {"every": 100, "vtk": False, "checkpoint_every": checkpoint_every}
    return Case.from_dict(d)


def _leaks_brute_force(nf, x, depth, face):
    hit = np.full(nf, -1)
    for i in range(nf):
        for j in range(x.shape[0] - 1, nf - 1, -1):
            if not face[j - nf] and np.linalg.norm(x[i] - x[j]) < depth:
                hit[i] = j
                break
    return hit


def test_the_leak_check_tells_water_in_a_crack_from_water_in_an_intact_solid():
    # a 6 x 3 block of solid particles; fluid particles placed inside some cubes. The two
    # middle columns' particles have lost bonds (crack faces): fluid there is not a leak
    rng = np.random.default_rng(3)
    gx, gy = np.meshgrid(np.arange(6) * DX, np.arange(3) * DX, indexing="ij")
    solid = np.column_stack([gx.ravel(), gy.ravel()])
    face = (np.abs(solid[:, 0] - 2.5 * DX) < DX).astype(np.bool_)  # columns 2 and 3
    fluid = solid[rng.choice(len(solid), 9, replace=False)] + rng.uniform(-0.3, 0.3, (9, 2)) * DX
    fluid = np.vstack([fluid, [[-2 * DX, 0.0], [2.5 * DX, 4 * DX]]])  # two well outside
    nf = len(fluid)
    x = np.ascontiguousarray(np.vstack([fluid, solid]))
    off, idx = brute_force_csr(x, 1.5 * DX)
    hit = np.empty(nf, np.int64)
    solid_leaks(nf, nf, x, off, idx, 0.5 * DX, face, hit)
    assert np.array_equal(hit, _leaks_brute_force(nf, x, 0.5 * DX, face))
    assert (hit >= 0).any() and (hit < 0).any()  # both kinds occur
    # with no crack face every fluid particle placed in a cube is a leak
    solid_leaks(nf, nf, x, off, idx, 0.5 * DX, np.zeros(len(solid), np.bool_), hit)
    assert np.count_nonzero(hit >= 0) == 9


def test_water_follows_into_an_opening_crack_and_the_run_logs_it(tmp_path):
    steps = 2000
    summary = run_case(notched_vessel(steps, checkpoint_every=steps), str(tmp_path), quiet=True)
    assert summary["status"] == "finished" and summary["step"] == steps
    rows = list(csv.DictReader(open(tmp_path / "series.csv")))
    final = rows[-1]
    broken = int(float(final["broken_bonds"]))
    assert broken > 20 and float(final["damage_max"]) > 0.5
    log = list(csv.DictReader(open(tmp_path / "broken_bonds.csv")))
    assert len(log) == broken
    assert "fluid_escaped" in final
    # the total momentum stays zero to round-off while the ring cracks
    scale = 1000 * np.pi * INNER**2 * 1.0  # kg m/s: the water's mass times 1 m/s
    for r in rows:
        assert abs(float(r["momentum_x"])) < 1e-9 * scale
        assert abs(float(r["momentum_y"])) < 1e-9 * scale
    # water is inside the notch, past the ring's inner face (the old check called that a leak)
    data = checkpoint.load(str(tmp_path / "checkpoint.npz"), "fsi")[0]
    nf = data["fluid.state.ids"].shape[0]
    xf = data["fluid.state.x"][:nf]
    r = np.hypot(xf[:, 0], xf[:, 1])
    in_notch = (r > INNER + DX) & (np.abs(xf[:, 1]) < DX) & (xf[:, 0] > 0)
    assert np.count_nonzero(in_notch) >= 2


def test_a_coupled_run_restarts_bit_for_bit_after_bonds_broke(tmp_path):
    n, half = 400, 250  # the first bonds break at about step 150
    run_case(notched_vessel(n, checkpoint_every=n), str(tmp_path / "whole"), quiet=True)
    run_case(notched_vessel(half, checkpoint_every=half), str(tmp_path / "half"), quiet=True)
    mid = checkpoint.load(str(tmp_path / "half" / "checkpoint.npz"), "fsi")[0]
    assert np.isfinite(mid["solid.state.bond_broken_t"]).any()
    run_case(notched_vessel(n, checkpoint_every=n), str(tmp_path / "resumed"), quiet=True,
             restart=str(tmp_path / "half" / "checkpoint.npz"))  # fmt: skip
    a = checkpoint.load(str(tmp_path / "whole" / "checkpoint.npz"), "fsi")[0]
    b = checkpoint.load(str(tmp_path / "resumed" / "checkpoint.npz"), "fsi")[0]
    assert a.keys() == b.keys()
    for key in a:
        assert np.array_equal(a[key], b[key]), key
    assert (
        open(tmp_path / "whole" / "broken_bonds.csv").read()
        == open(tmp_path / "resumed" / "broken_bonds.csv").read()
    )


def test_fluid_at_a_crack_face_is_not_a_leak_inside_an_intact_particle_it_is():
    sim = notched_vessel(10).build(log=None)
    sim.run(steps=5)
    m = sim.solid.model
    face = np.flatnonzero(m.precrack_face)
    assert face.size and not sim.crack_faces()[0]
    xs = sim.solid.state.positions(m.X)
    # inside the cube of a particle at the notch's face: water in the crack, the run goes on
    sim.fstate.x[0] = xs[face[0]] + 0.1 * DX
    sim.nlist.x_built = None  # force the rebuild that checks
    sim.run(steps=1)
    # inside the cube of an intact particle: a leak
    sim.fstate.x[0] = xs[0] + 0.1 * DX
    sim.nlist.x_built = None
    with pytest.raises(SimulationError, match="crossed into the solid"):
        sim.run(steps=2)


def test_once_the_solid_has_cracked_fluid_outside_the_container_is_counted_not_a_leak():
    intact = notched_vessel(10).build(log=None)
    intact.fstate.x[3] = (0.6, 0.0)  # outside the ring, no bond broken yet: a leak
    intact.nlist.x_built = None
    with pytest.raises(SimulationError, match="left the container"):
        intact.run(steps=2)
    sim = notched_vessel(300).build(log=None)
    sim.run(steps=300)
    assert sim.cracked and sim.escaped_fluid() == 0
    sim.fstate.x[3] = (0.6, 0.0)
    sim.nlist.x_built = None
    sim.run(steps=2)
    assert sim.escaped_fluid() == 1
