"""TOML case files -> checked options -> builders, for solid, fluid and coupled cases."""

from .fluid import FluidCase
from .fsi import FSICase
from .solid import CASES_DIR, Case, builtin_case_dict

__all__ = ["CASES_DIR", "Case", "FSICase", "FluidCase", "builtin_case_dict"]
