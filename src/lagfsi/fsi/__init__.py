"""Fluid–structure interaction: the only sub-package that imports both solid/ and fluid/.

:class:`CouplingOptions` and the interface kernels (:mod:`lagfsi.fsi.coupling`);
:class:`CoupledSimulation`, the multi-rate coupled step and its run loop.
"""

from .coupling import CouplingOptions
from .simulation import CoupledSimulation, with_solid_walls

__all__ = ["CouplingOptions", "CoupledSimulation", "with_solid_walls"]
