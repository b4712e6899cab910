"""Small models shared by the tests."""

import numpy as np

from lagfsi.solid.forces import ForceEvaluator
from lagfsi.solid.material import ElasticSolid
from lagfsi.solid.model import ModelBuilder, SolidOptions
from lagfsi.solid.state import State

STEELISH = ElasticSolid(E=200e9, nu=0.3, rho=7800.0, name="steelish")


def energy_drift(sim, length: float, depth: float, periods: int = 20) -> float:
    """The largest |E(t)/E(0) - 1| of a vibrating 2-D (plane strain) cantilever ``sim``, run
    for ``periods`` periods of its first bending mode and sampled 4 times a period; E is the
    free particles' kinetic energy plus the strain energy. The period is Euler-Bernoulli's,
    omega = 1.875104^2 sqrt(E' H^2 / (12 rho)) / L^2 (docs/validation.md §6), for the free
    ``length`` L and ``depth`` H [m]."""
    from lagfsi.solid.results import strain_energy

    m, s = sim.model, sim.state
    free = sim.free[:, 0] > 0

    def energy() -> float:
        return strain_energy(m, s) + 0.5 * np.sum(m.mass[free, None] * s.v[free] ** 2)

    mat = m.materials[0]
    e_ps = mat.E / (1 - mat.nu**2)
    period = 2 * np.pi * length**2 / (1.875104**2 * np.sqrt(e_ps * depth**2 / (12 * mat.rho)))
    chunk = int(period / sim.dt / 4)
    sim.forces(s)
    e0 = energy()
    drift = 0.0
    for _ in range(4 * periods):
        sim.run(steps=chunk)
        drift = max(drift, abs(energy() / e0 - 1))
    return drift


def block(dim=3, n=5, dx=0.01, options=None, plane="strain", material=STEELISH):
    b = ModelBuilder(dim, dx, plane=plane)
    b.add_box("block", (n,) * dim, material)
    return b.build(options or SolidOptions())


def forces_at(model, u):
    """Total force (N, dim) on every particle for displacement u."""
    fe = ForceEvaluator(model)
    s = State.at_rest(model.n, model.dim)
    s.u[:] = u
    fe(s)
    return s.force.copy(), s


def rotation(dim, angle):
    c, s = np.cos(angle), np.sin(angle)
    if dim == 2:
        return np.array([[c, -s], [s, c]])
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]]) @ np.array(
        [[1, 0, 0], [0, c, -s], [0, s, c]]
    )


def read_vtu(path):
    """(points, {field: array}) of a .vtu file, read back with the VTK library itself."""
    from vtk.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader

    r = vtkXMLUnstructuredGridReader()
    r.SetFileName(str(path))
    r.Update()
    grid = r.GetOutput()
    pd = grid.GetPointData()
    return grid.GetNumberOfPoints(), {
        pd.GetArrayName(k): vtk_to_numpy(pd.GetArray(k)) for k in range(pd.GetNumberOfArrays())
    }


def to_toml(d: dict) -> str:
    """A small TOML writer for the case dicts of the tests (tables, arrays of tables, one
    level of named sub-tables such as [materials.NAME]); checked by reading it back."""
    import json
    import tomllib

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
        elif body and all(isinstance(v, dict) for v in body.values()):
            for name, sub in body.items():
                out.append(f"[{table}.{name}]")
                out += [f"{k} = {val(v)}" for k, v in sub.items()]
        else:
            out.append(f"[{table}]")
            out += [f"{k} = {val(v)}" for k, v in body.items()]
    text = "\n".join(out) + "\n"
    assert tomllib.loads(text) == d
    return text
