"""Small models shared by the tests."""

import numpy as np

from lagfsi.solid.forces import ForceEvaluator
from lagfsi.solid.material import ElasticSolid
from lagfsi.solid.model import ModelBuilder, SolidOptions
from lagfsi.solid.state import State

STEELISH = ElasticSolid(E=200e9, nu=0.3, rho=7800.0, name="steelish")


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
