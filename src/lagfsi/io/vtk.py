"""ParaView output: one ``.vtu`` file of vertex cells per frame, indexed by a ``.pvd`` file.

Written with meshio (binary XML VTU), atomically. Physics-agnostic: a frame is points (N, dim)
[m] and per-point fields (N,) or (N, k) that the caller names (the solid's, the fluid's:
``lagfsi.run.solid`` and ``lagfsi.run.fluid``; their units are listed in docs/outputs.md).
2-D points and vectors are written with z = 0.
"""

from __future__ import annotations

import glob
import os
from xml.sax.saxutils import quoteattr

import meshio
import numpy as np

from .atomic import atomic_path, write_text_atomic


def pad3(a: np.ndarray) -> np.ndarray:
    """(N, 2) -> (N, 3) with z = 0; (N, 3) as it is."""
    if a.shape[1] == 3:
        return a
    out = np.zeros((a.shape[0], 3))
    out[:, : a.shape[1]] = a
    return out


def write_points(path: str, points: np.ndarray, fields: dict[str, np.ndarray]) -> None:
    """Write ``points`` (N, dim) [m] and their ``fields`` to ``path`` (.vtu), atomically."""
    points = pad3(np.asarray(points, float))
    cells = [("vertex", np.arange(points.shape[0], dtype=np.int64).reshape(-1, 1))]
    mesh = meshio.Mesh(points, cells, point_data=fields)
    with atomic_path(path, suffix=".vtu") as tmp:
        mesh.write(tmp, file_format="vtu", binary=True)


class VtkSeries:
    """A time series of frames ``name_STEP.vtu`` in ``folder`` with its ``name.pvd`` index."""

    def __init__(self, folder: str, name: str = "particles") -> None:
        self.folder = folder
        self.name = name
        self.entries: list[tuple[float, str]] = []
        os.makedirs(folder, exist_ok=True)

    def add(self, step: int, t: float, points: np.ndarray, fields: dict[str, np.ndarray]) -> str:
        """Write the frame of ``step`` at time ``t`` [s]; returns its file name."""
        fname = f"{self.name}_{step:08d}.vtu"
        write_points(os.path.join(self.folder, fname), points, fields)
        self.entries = [e for e in self.entries if e[1] != fname] + [(t, fname)]
        self._write_index()
        return fname

    def keep_until(self, t: float) -> None:
        """Keep the frames of an earlier run in this folder up to time ``t`` [s] (a restart
        continuing that run): nothing written before is lost."""
        import xml.etree.ElementTree as ET

        index = os.path.join(self.folder, f"{self.name}.pvd")
        if not os.path.exists(index):
            return
        try:
            sets = ET.parse(index).getroot().iter("DataSet")
            self.entries = [
                (float(e.get("timestep")), e.get("file"))
                for e in sets
                if float(e.get("timestep")) <= t
                and os.path.exists(os.path.join(self.folder, e.get("file")))
            ]
        except ET.ParseError:
            self.entries = []
        # frames of this series not in the kept index are stale (past the checkpoint)
        kept = {f for _, f in self.entries}
        for path in glob.glob(os.path.join(self.folder, f"{self.name}_*.vtu")):
            if os.path.basename(path) not in kept:
                os.unlink(path)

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
