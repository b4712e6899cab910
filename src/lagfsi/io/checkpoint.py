"""Checkpoints: the full state of a simulation in one ``.npz`` file, written atomically.

Holds every array and scalar of the :class:`~lagfsi.state.State`, the contact list's build
positions (so a restart rebuilds exactly the same candidate lists and sums forces in the same
order: bit-identical continuation), the time step, and the case text it came from.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..solid.simulation import Simulation
from .atomic import atomic_path

FORMAT = 1


def save(path: str, sim: Simulation, case_text: str = "") -> None:
    """Write ``sim``'s state to ``path`` atomically."""
    data: dict[str, np.ndarray] = {
        "format": np.array(FORMAT),
        "dt": np.array(sim.dt),
        "case_text": np.array(case_text),
    }
    for k, v in vars(sim.state).items():
        if isinstance(v, np.ndarray):
            data[f"state.{k}"] = v
        elif isinstance(v, (int, float, np.integer, np.floating)):
            data[f"scalar.{k}"] = np.array(v)
    built = sim.forces.contacts.x_built
    if built is not None:
        data["contacts.x_built"] = built
    with atomic_path(path, suffix=".npz") as tmp, open(tmp, "wb") as fh:
        np.savez(fh, **data)


def load(path: str) -> dict[str, np.ndarray]:
    try:
        with np.load(path, allow_pickle=False) as f:
            data = {k: f[k] for k in f.files}
    except (OSError, ValueError) as exc:
        raise InputError("restart", path, f"a lagfsi checkpoint file (.npz) ({exc})") from None
    if int(data.get("format", -1)) != FORMAT:
        raise InputError("restart", path, f"a checkpoint of format {FORMAT}")
    return data


def restore(sim: Simulation, data: dict[str, np.ndarray]) -> None:
    """Put a loaded checkpoint into ``sim`` (built from the same case)."""
    st = sim.state
    for key, value in data.items():
        kind, _, name = key.partition(".")
        if kind == "state":
            current = getattr(st, name, None)
            if not isinstance(current, np.ndarray) or current.shape != value.shape:
                raise InputError(
                    "restart",
                    key,
                    f"a checkpoint of this case (shape {None if current is None else current.shape})",
                )
            current[...] = value
        elif kind == "scalar":
            setattr(st, name, type(getattr(st, name))(value))
    sim.dt = float(data["dt"])
    if "contacts.x_built" in data:
        sim.forces.contacts.x_built = None
        sim.forces.contacts.update(data["contacts.x_built"])
    sim._good = st.snapshot()
