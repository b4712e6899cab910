"""ParaView output: one ``.vtu`` file of vertex cells per frame, indexed by a ``.pvd`` file.

Written with meshio (binary XML VTU). Per-particle fields: displacement [m], velocity [m/s],
force [N], stress (3x3, flattened row-major to 9 components) [Pa], von_mises [Pa], body id,
and the reference position [m]. 2-D models are written with z = 0.
Fluid frames (:func:`write_fluid_frame`): velocity [m/s], density [kg/m^3], pressure [Pa],
kind (0 fluid, 1 wall), id (the fluid particle's builder number; the wall's index for walls).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from xml.sax.saxutils import quoteattr

import meshio
import numpy as np

from ..solid.model import Model
from ..solid.results import stress, von_mises
from ..solid.state import State
from .atomic import atomic_path, write_text_atomic


def _pad3(a: np.ndarray) -> np.ndarray:
    if a.shape[1] == 3:
        return a
    out = np.zeros((a.shape[0], 3))
    out[:, : a.shape[1]] = a
    return out


def particle_fields(model: Model, state: State) -> dict[str, np.ndarray]:
    """The per-particle fields written to every frame (SI units)."""
    sig = stress(model, state)
    return {
        "displacement": _pad3(state.u),
        "velocity": _pad3(state.v),
        "force": _pad3(state.force),
        "stress": sig.reshape(-1, 9),
        "von_mises": von_mises(sig),
        "body": model.body_of.astype(np.int32),
        "reference_position": _pad3(model.X),
    }


def write_frame(path: str, model: Model, state: State) -> None:
    """Write the current particles and fields to ``path`` (.vtu), atomically."""
    points = _pad3(state.positions(model.X))
    cells = [("vertex", np.arange(model.n, dtype=np.int64).reshape(-1, 1))]
    mesh = meshio.Mesh(points, cells, point_data=particle_fields(model, state))
    with atomic_path(path, suffix=".vtu") as tmp:
        mesh.write(tmp, file_format="vtu", binary=True)


def write_fluid_frame(path: str, model, state, walls: bool = True) -> None:
    """Write a FluidModel's particles (fluid rows in builder order, then the wall rows if
    ``walls``) and their fields to ``path`` (.vtu), atomically."""
    f = state.fluid_fields()
    nf, nw = model.n_fluid, (model.n_wall if walls else 0)
    sl = slice(nf, nf + nw)
    points = _pad3(np.concatenate([f["x"], state.x[sl]]))
    fields = {
        "velocity": _pad3(np.concatenate([f["v"], state.v[sl]])),
        "density": np.concatenate([f["rho"], state.rho[sl]]),
        "pressure": np.concatenate([f["p"], state.p[sl]]),
        "kind": np.concatenate([np.zeros(nf, np.int32), np.ones(nw, np.int32)]),
        "id": np.concatenate([np.arange(nf), model.wall_of[:nw]]).astype(np.int32),
    }
    cells = [("vertex", np.arange(nf + nw, dtype=np.int64).reshape(-1, 1))]
    mesh = meshio.Mesh(points, cells, point_data=fields)
    with atomic_path(path, suffix=".vtu") as tmp:
        mesh.write(tmp, file_format="vtu", binary=True)


class VtkSeries:
    """A time series of frames in ``folder`` with its ``name.pvd`` index; ``writer(path, model,
    state)`` writes one frame (default :func:`write_frame`, the solid's)."""

    def __init__(
        self, folder: str, name: str = "particles", writer: Callable | None = None
    ) -> None:
        self.folder = folder
        self.name = name
        self.writer = writer or write_frame
        self.entries: list[tuple[float, str]] = []
        os.makedirs(folder, exist_ok=True)

    def add(self, model: Model, state: State) -> str:
        fname = f"{self.name}_{state.step:08d}.vtu"
        self.writer(os.path.join(self.folder, fname), model, state)
        self.entries = [e for e in self.entries if e[1] != fname] + [(state.t, fname)]
        self._write_index()
        return fname

    def _write_index(self) -> None:
        rows = "\n".join(
            f'    <DataSet timestep="{t:.17g}" part="0" file={quoteattr(f)}/>'
            for t, f in self.entries
        )
        text = (
            '<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n  <Collection>\n'
            f"{rows}\n  </Collection>\n</VTKFile>\n"
        )
        write_text_atomic(os.path.join(self.folder, f"{self.name}.pvd"), text)
