"""Running a case into an output folder: one driver (:mod:`lagfsi.run.common`) with a hook per
physics (:mod:`lagfsi.run.solid`, :mod:`lagfsi.run.fluid`, :mod:`lagfsi.run.fsi`: the
simulation, its series and frames); ``lagfsi info`` (:mod:`lagfsi.run.info`) and parameter
sweeps on Dask (:mod:`lagfsi.run.sweep`)."""

from . import fluid, fsi, solid  # noqa: F401  (each registers its physics with the driver)
from .common import PhysicsRun, run_case
from .info import describe_case
from .sweep import parse_set, read_table
from .sweep import sweep as run_sweep

__all__ = ["PhysicsRun", "describe_case", "parse_set", "read_table", "run_case", "run_sweep"]
