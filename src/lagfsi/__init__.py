"""lagfsi: meshless Lagrangian particle mechanics for solids, fluids and their interaction.

The public API in one import::

    import lagfsi as lf
    b = lf.ModelBuilder(dim=3, dx=0.0234)
    b.add_box("bar", (5, 11, 5), lf.STEEL)
    ...
    sim = lf.Simulation(b.build())
    sim.solve_static()
"""

import os as _os

# Numba's OpenMP threads spin while waiting by default; on a machine where another process
# holds the second core that makes every parallel loop 5-10x slower. Sleeping waits cost
# little here. Set OMP_WAIT_POLICY yourself (before importing lagfsi) to override.
_os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

from .core import Annulus, Box, Disk, Region, all_region, box_region, face_region, slab_region
from .errors import InputError, SimulationError
from .solid import (
    STEEL,
    BodyForce,
    Displacement,
    ElasticSolid,
    Free,
    HalfSpace,
    Model,
    ModelBuilder,
    ParticleRigid,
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
    contact_pressure,
    fixed,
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
    "Annulus",
    "BodyForce",
    "Box",
    "Disk",
    "Displacement",
    "ElasticSolid",
    "InputError",
    "Model",
    "ModelBuilder",
    "Pressure",
    "Region",
    "STEEL",
    "Simulation",
    "SimulationError",
    "SolidOptions",
    "State",
    "StaticInfo",
    "Traction",
    "Velocity",
    "all_region",
    "box_region",
    "face_region",
    "fixed",
    "reaction",
    "roller",
    "section_average",
    "slab_region",
    "strain",
    "stress",
    "von_mises",
    "Free",
    "HalfSpace",
    "ParticleRigid",
    "Prescribed",
    "RigidBox",
    "RigidContact",
    "RigidCylinder",
    "RigidDisk",
    "RigidSphere",
    "contact_pressure",
    "rigid_reaction",
    "strain_energy",
]
