"""Golden checksums: seven small runs (solid 2-D with damping, 3-D with a rigid sphere and
friction, pair bonds; a fluid dam break and a periodic Poiseuille channel with summation
density; a coupled vessel, wall and repulsive coupling) must give, bit for bit, the final states
the code gave before the package was split into sub-packages (tests/data/golden.json).

This guards refactors, not physics: the physics is checked against analytical references
elsewhere. The checksums are exact for the numba and NumPy versions *and the CPU* they were
taken with: the 3-D rigid run differs in its last bits on an AMD EPYC from the machine that took
them, with the same versions (its summary numbers agree to all 17 digits; the cause is not
traced). Retaken on that AMD EPYC when the bond loops took LLVM's fast-math flags
(lagfsi.solid.correspondence.FAST): the four runs with a correspondence solid moved by at most
1.6e-14 in their summary numbers, the others not at all. The two fluid runs retaken when
the 2-D fluid default became h = 2 dx (docs/design-notes.md); the Poiseuille run again when
the corrector stopped resetting a summation density to its pre-step value (its positions and
velocities bit for bit the same, its stored density and pressure now the sums). So a checksum
that differs under the same versions is compared with the stored summary numbers to 1e-12, with
a warning; under other versions (a new compiler may reorder a sum) to 1e-9.
"""

import hashlib
import json
import pathlib
import tomllib
import warnings

import numba
import numpy as np
import pytest

from lagfsi.case import Case
from lagfsi.fluid import FluidSimulation
from lagfsi.solid import Simulation

GOLDEN = json.loads((pathlib.Path(__file__).parent / "data" / "golden.json").read_text())

SOLID_2D = """
[simulation]
dim = 2
plane = "strain"
dx = 0.005
mode = "dynamic"
steps = 300
[solid]
viscosity = 0.05
[materials.steel]
E = 207e9
nu = 0.3
rho = 7800.0
[[bodies]]
name = "beam"
material = "steel"
shape = { type = "box", counts = [20, 4] }
[[regions]]
name = "clamp"
type = "face"
axis = 0
side = "min"
depth = 2
[[regions]]
name = "tip"
type = "face"
axis = 0
side = "max"
[[conditions]]
type = "fixed"
region = "clamp"
[[conditions]]
type = "traction"
region = "tip"
traction = [0.0, -2.0e6]
"""

SOLID_3D_RIGID = """
[simulation]
dim = 3
dx = 1e-3
mode = "dynamic"
steps = 150
[materials.steel]
E = 207e9
nu = 0.3
rho = 7800.0
[[bodies]]
name = "block"
material = "steel"
shape = { type = "box", counts = [9, 9, 5], origin = [-0.0045, -0.0045, 0.0] }
[[rigid_bodies]]
name = "sphere"
shape = { type = "sphere", centre = [0.0, 0.0, 0.015], radius = 0.01 }
motion = { type = "prescribed", velocity = [0.0, 0.0, -2.0], ramp_time = 1e-6 }
contact = { stiffness = 10.0, friction = 0.3 }
[[regions]]
name = "base"
type = "face"
axis = 2
side = "min"
[[conditions]]
type = "fixed"
region = "base"
"""

SOLID_PAIR = SOLID_2D.replace("[solid]\nviscosity = 0.05", '[solid]\nmodel = "pair_bond"')

FLUID_DAM = """
[simulation]
physics = "fluid"
dim = 2
dx = 0.01
gravity = [0.0, -9.81]
steps = 300
[liquid]
rho0 = 1000.0
c0 = 19.809088823063014
[[fluid_bodies]]
shape = { type = "box", lower = [0.0, 0.0], upper = [0.1, 0.2] }
hydrostatic_surface = 0.2
[tank]
lower = [0.0, 0.0]
upper = [0.4, 0.3]
"""

FLUID_POIS = """
[simulation]
physics = "fluid"
dim = 2
dx = 5e-5
gravity = [2e-4, 0.0]
steps = 200
[liquid]
rho0 = 1000.0
c0 = 0.00447213595499958
nu = 1e-6
[fluid]
viscosity = "laminar"
wall_viscosity = "no_slip"
density = "summation"
kernel = "cubic_spline"
[[fluid_bodies]]
shape = { type = "box", lower = [0.0, 0.0], upper = [0.001, 0.001] }
[periodic]
x = [0.0, 0.001]
[tank]
lower = [0.0, 0.0]
upper = [0.001, 0.001]
top = true
"""

FSI_VESSEL = """
[simulation]
physics = "fsi"
dim = 2
dx = 0.0234
plane = "strain"
steps = 60
[coupling]
method = "wall"
container = { type = "disk", centre = [0.0, 0.0], radius = 0.585 }
[materials.steel]
E = 207e9
nu = 0.3
rho = 7800.0
[[bodies]]
name = "ring"
material = "steel"
shape = { type = "annulus", centre = [0.0, 0.0], inner = 0.351, outer = 0.468 }
[liquid]
rho0 = 1000.0
K = 2.15e9
[[fluid_bodies]]
shape = { type = "disk", centre = [0.0, 0.0], radius = 0.351 }
pressure = 101325.0
mass_at = "initial"
"""

FSI_REPULSIVE = FSI_VESSEL.replace('method = "wall"', 'method = "repulsive"').replace(
    "steps = 60", "steps = 30"
)


def digest(arrays):
    h = hashlib.sha256()
    for a in arrays:
        a = np.ascontiguousarray(a)
        h.update(str(a.dtype).encode() + str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


RUNS = {
    "solid_2d": ("solid", SOLID_2D),
    "solid_3d_rigid": ("solid", SOLID_3D_RIGID),
    "solid_pair": ("solid", SOLID_PAIR),
    "fluid_dam": ("fluid", FLUID_DAM),
    "fluid_poiseuille": ("fluid", FLUID_POIS),
    "fsi_wall": ("fsi", FSI_VESSEL),
    "fsi_repulsive": ("fsi", FSI_REPULSIVE),
}


def final_arrays(kind, text):
    """The run's final state arrays, in a fixed order."""
    data = tomllib.loads(text)
    steps = data["simulation"]["steps"]
    if kind == "solid":
        sim = Simulation(Case.from_dict(data).build(), log=None)
        sim.run(steps=steps)
        s = sim.state
        return [s.u, s.v, s.f_int, s.f_contact, s.f_rigid, s.rb_x, s.rb_force, np.array(s.t)]
    if kind == "fluid":
        sim = FluidSimulation(Case.from_dict(data).build(), log=None)
        sim.run(steps=steps)
        s = sim.state
        return [s.x, s.v, s.rho, s.p, s.ids, np.array(s.t)]
    sim = Case.from_dict(data).build(log=None)
    sim.run(steps=steps)
    f, s = sim.fstate, sim.solid.state
    return [f.x, f.v, f.rho, f.p, s.u, s.v, sim.f_solid, np.array(f.t)]


def summary(arrays):
    """A few numbers per run for the comparison under other library versions."""
    return [float(np.sum(np.abs(a))) for a in arrays]


SAME_VERSIONS = (numba.__version__, np.__version__) == tuple(GOLDEN["versions"])


@pytest.mark.filterwarnings("ignore:solid.model = 'pair_bond' pins")
@pytest.mark.parametrize("name", list(RUNS))
def test_run_matches_the_golden_checksum(name):
    arrays = final_arrays(*RUNS[name])
    if SAME_VERSIONS:
        if digest(arrays) != GOLDEN["checksums"][name]:
            warnings.warn(f"{name}: not bit for bit on this CPU; compared to 1e-12", stacklevel=1)
            assert np.allclose(summary(arrays), GOLDEN["summaries"][name], rtol=1e-12, atol=0)
    else:  # pragma: no cover - depends on the installed versions
        assert np.allclose(summary(arrays), GOLDEN["summaries"][name], rtol=1e-9, atol=0)


if __name__ == "__main__":  # pragma: no cover - `python -m tests.test_golden` rewrites the file
    golden = {"versions": [numba.__version__, np.__version__], "checksums": {}, "summaries": {}}
    for name, (kind, text) in RUNS.items():
        arrays = final_arrays(kind, text)
        golden["checksums"][name] = digest(arrays)
        golden["summaries"][name] = summary(arrays)
    path = pathlib.Path(__file__).parent / "data" / "golden.json"
    path.write_text(json.dumps(golden, indent=1) + "\n")
    print(f"wrote {path}")
