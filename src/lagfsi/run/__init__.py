"""Running a case into an output folder: one driver (:mod:`lagfsi.run.common`) with a hook per
physics (:mod:`lagfsi.run.solid`, :mod:`lagfsi.run.fluid`, :mod:`lagfsi.run.fsi`: the
simulation, its series and frames); ``lagfsi info`` (:mod:`lagfsi.run.info`) and parameter
sweeps on Dask (:mod:`lagfsi.run.sweep`); a live view, movie or screenshot of a run
(:mod:`lagfsi.run.live`)."""

from . import fluid, fsi, solid  # noqa: F401  (each registers its physics with the driver)
from .common import PhysicsRun, run_case
from .info import describe_case
from .live import ViewRequest
from .sweep import local_cluster, parse_set, read_table
from .sweep import sweep as run_sweep

__all__ = [
    "PhysicsRun", "ViewRequest", "describe_case", "local_cluster", "parse_set", "read_table",
    "run_case", "run_sweep",
]  # fmt: skip
