"""TOML case files -> checked tables -> builders, for solid, fluid and coupled cases.

``Case.load(path)`` (or ``Case.from_dict(data, folder)``) reads a case file and picks its
physics from ``[simulation] physics``: :class:`SolidCase`, :class:`FluidCase` or
:class:`FSICase`. Each table is an options class declared once (:mod:`lagfsi.case.schema`);
``docs/case-files.md`` is generated from them (:mod:`lagfsi.case.reference`).
"""

from .fluid import FluidCase
from .fsi import FSICase
from .schema import Case, PointsShape, build_shape
from .solid import SolidCase

__all__ = ["Case", "FSICase", "FluidCase", "PointsShape", "SolidCase", "build_shape"]
