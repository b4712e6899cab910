"""Files: ParaView output (VTK), time-series CSV, checkpoints. Everything is written atomically:
to a temporary file in the same folder, then renamed over the target, so a run killed while
writing leaves the previous file whole."""

from . import checkpoint
from .atomic import atomic_path, write_text_atomic
from .vtk import VtkSeries, pad3, write_points

__all__ = [
    "VtkSeries",
    "atomic_path",
    "checkpoint",
    "pad3",
    "write_points",
    "write_text_atomic",
]
