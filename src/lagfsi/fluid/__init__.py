"""Weakly-compressible SPH water; never imports solid/.

The liquid (:class:`Fluid`, :data:`WATER`) and the method's choices (:class:`FluidOptions`);
the static :class:`FluidModel` and the changing :class:`FluidState`, made by
:class:`FluidBuilder`; one step's pieces (:mod:`lagfsi.fluid.step`) and the run loop
(:class:`FluidSimulation`).
"""

from .builder import FluidBuilder
from .liquid import WATER, Fluid
from .model import FluidModel, FluidState
from .open_boundary import OpenBoundary, classify, hold, impose, min_layers
from .options import FluidOptions
from .packing import gradient_moment, pack_fluid_points
from .shifting import SURFACE_LAMBDA, shift_particles
from .simulation import FluidSimulation
from .sph import ETA2_ARTIFICIAL, ETA2_LAMINAR
from .step import (
    VerletList,
    check_leaks,
    correct,
    fluid_rates,
    fluid_state_problem,
    fluid_step,
    kick_drift,
    leaked,
    predict,
    time_step_limits,
)
from .walls import find_leaks, guard_reaction, wall_forces, wall_reaction

__all__ = [
    "WATER", "Fluid", "FluidBuilder", "FluidModel", "FluidState", "FluidOptions",
    "gradient_moment", "pack_fluid_points", "SURFACE_LAMBDA", "shift_particles", "FluidSimulation", "ETA2_ARTIFICIAL",
    "ETA2_LAMINAR", "VerletList", "check_leaks", "correct", "fluid_rates",
    "fluid_state_problem", "fluid_step", "kick_drift", "leaked", "predict", "time_step_limits",
    "find_leaks", "guard_reaction", "wall_forces", "wall_reaction", "OpenBoundary", "classify", "hold", "impose", "min_layers",
]  # fmt: skip
