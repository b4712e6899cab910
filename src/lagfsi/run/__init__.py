"""Running a case into an output folder: frames, series, checkpoints, log and summary."""

from .common import run_case

__all__ = ["run_case"]
