"""lagfsi: meshless Lagrangian particle mechanics for solids, fluids and their interaction.

The public API of all three physics in one import::

    import lagfsi as lf
    b = lf.ModelBuilder(dim=3, dx=0.0234)          # a solid (lagfsi.solid)
    b.add_box("bar", (5, 11, 5), lf.STEEL)
    sim = lf.Simulation(b.build())
    water = lf.FluidBuilder(2, 0.01, lf.WATER)      # a fluid (lagfsi.fluid)
    case = lf.Case.load("my_case.toml")             # a case file (lagfsi.case)
    lf.run_case(case, "out/my_case")                # run it into a folder (lagfsi.run)

The sub-packages: :mod:`lagfsi.core` (kernels, neighbours, shapes, options),
:mod:`lagfsi.solid`, :mod:`lagfsi.fluid`, :mod:`lagfsi.fsi` (the coupling),
:mod:`lagfsi.case` (case files), :mod:`lagfsi.run` (runs into a folder, sweeps),
:mod:`lagfsi.io` (files) and :mod:`lagfsi.validation` (the validation cases).
"""

import os as _os

# Numba's OpenMP threads spin while waiting by default; on a machine where another process
# holds the second core that makes every parallel loop 5-10x slower. Sleeping waits cost
# little here. Set OMP_WAIT_POLICY yourself (before importing lagfsi) to override.
_os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

# Every lagfsi process takes a numba cache slot of its own, before numba reads its settings:
# two processes compiling into one cache can corrupt it (lagfsi.numba_cache).
from . import numba_cache as _numba_cache  # noqa: E402

_numba_cache.claim_from_environment()

from .case import Case  # noqa: E402
from .core import (  # noqa: E402
    Annulus,
    Box,
    Cylinder,
    Difference,
    Disk,
    Polygon,
    Region,
    Union,
    all_region,
    box_region,
    face_region,
    slab_region,
)
from .errors import InputError, SimulationError  # noqa: E402
from .fluid import WATER, Fluid, FluidBuilder, FluidOptions, FluidSimulation  # noqa: E402
from .fsi import CoupledSimulation, CouplingOptions  # noqa: E402
from .run import run_case  # noqa: E402
from .solid import (  # noqa: E402
    STEEL,
    BodyForce,
    Displacement,
    ElasticSolid,
    Free,
    HalfSpace,
    Model,
    ModelBuilder,
    ParticleRigid,
    Precrack,
    Prescribed,
    Pressure,
    RigidBox,
    RigidContact,
    RigidCylinder,
    RigidDisk,
    RigidSphere,
    Simulation,
    SolidOptions,
    State,
    StaticInfo,
    Traction,
    Velocity,
    broken_bond_log,
    contact_pressure,
    damage,
    fixed,
    intact_family,
    reaction,
    rigid_reaction,
    roller,
    section_average,
    strain,
    strain_energy,
    stress,
    von_mises,
)

__version__ = "0.1.0"

__all__ = [
    # shapes and regions (lagfsi.core)
    "Annulus", "Box", "Cylinder", "Difference", "Disk", "Polygon", "Region", "Union",
    "all_region", "box_region", "face_region", "slab_region",
    # errors
    "InputError", "SimulationError",
    # solids (lagfsi.solid)
    "STEEL", "ElasticSolid", "Model", "ModelBuilder", "SolidOptions", "State", "Simulation",
    "StaticInfo", "BodyForce", "Displacement", "Pressure", "Traction", "Velocity", "fixed",
    "roller", "Free", "HalfSpace", "ParticleRigid", "Prescribed", "RigidBox", "RigidContact",
    "RigidCylinder", "RigidDisk", "RigidSphere", "contact_pressure", "reaction",
    "rigid_reaction", "section_average", "strain", "strain_energy", "stress", "von_mises",
    "Precrack", "broken_bond_log", "damage", "intact_family",
    # fluids (lagfsi.fluid) and their coupling (lagfsi.fsi)
    "WATER", "Fluid", "FluidBuilder", "FluidOptions", "FluidSimulation", "CoupledSimulation",
    "CouplingOptions",
    # case files and runs
    "Case", "run_case",
]  # fmt: skip
