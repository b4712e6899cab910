"""Fluid–structure interaction: the only sub-package that imports both solid/ and fluid/.

:class:`CouplingOptions` and the interface kernels (:mod:`lagfsi.fsi.coupling`);
:class:`CoupledSimulation`, the multi-rate coupled step and its run loop.
"""

from .coupling import CouplingOptions, with_solid_walls
from .simulation import CoupledSimulation

__all__ = ["CouplingOptions", "CoupledSimulation", "with_solid_walls"]
