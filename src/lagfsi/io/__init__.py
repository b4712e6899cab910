"""Files: ParaView output (VTK), time-series CSV, checkpoints. Everything is written atomically:
to a temporary file in the same folder, then renamed over the target, so a run killed while
writing leaves the previous file whole."""

from .atomic import atomic_path, write_text_atomic

__all__ = ["atomic_path", "write_text_atomic"]
