"""Fluid checkpoints: the full state of a :class:`~lagfsi.fluid_sim.FluidSimulation` in one
``.npz`` file, written atomically.

Holds every array and scalar of the :class:`~lagfsi.fluid_model.FluidState` (positions,
velocities, densities, pressures, rates, the fluid rows' current order ``ids``, t [s], step,
the last dt [s]), the Verlet list as it stands (its CSR rows, the positions it was built at and
its rebuild count: a restart neither re-sorts nor rebuilds early, so every later neighbour list
and summation order is the one of an uninterrupted run: bit-identical continuation), the
reference step dt0 [s] of the adaptive control, a few run-loop values of the caller
(``extra``: e.g. the settling-drag phase) and the case text it came from.

A solid checkpoint (:mod:`lagfsi.io.checkpoint`) has no ``fluid_format`` key, so each kind
refuses the other with an :class:`~lagfsi.errors.InputError`.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from .atomic import atomic_path

FORMAT = 1
SCALARS = {"t": float, "step": int, "dt": float}


def save(path: str, sim, case_text: str = "", extra: dict[str, float | str] | None = None) -> None:
    """Write ``sim`` (a FluidSimulation, between steps) to ``path`` atomically. ``extra``: run-loop
    values (numbers or strings) to give back from :func:`restore`."""
    st, nl = sim.state, sim.nlist
    data: dict[str, np.ndarray] = {
        "fluid_format": np.array(FORMAT),
        "case_text": np.array(case_text),
        "dt0": np.array(sim.dt0),
        "nlist.offsets": nl.offsets,
        "nlist.indices": nl.indices,
        "nlist.rebuilds": np.array(nl.rebuilds),
    }
    if nl.x_built is not None:
        data["nlist.x_built"] = nl.x_built
    for k, v in vars(st).items():
        if isinstance(v, np.ndarray):
            data[f"state.{k}"] = v
    for k in SCALARS:
        data[f"scalar.{k}"] = np.array(getattr(st, k))
    for k, v in (extra or {}).items():
        data[f"extra.{k}"] = np.array(v)
    with atomic_path(path, suffix=".npz") as tmp, open(tmp, "wb") as fh:
        np.savez(fh, **data)


def load(path: str) -> dict[str, np.ndarray]:
    """Read a fluid checkpoint; InputError (field ``restart``) if it is not one."""
    try:
        with np.load(path, allow_pickle=False) as f:
            data = {k: f[k] for k in f.files}
    except (OSError, ValueError, EOFError) as exc:
        raise InputError("restart", path, f"a lagfsi checkpoint file (.npz) ({exc})") from None
    if "fluid_format" not in data:
        what = "a solid case's checkpoint" if "format" in data else "not a lagfsi checkpoint"
        raise InputError("restart", path, f"a checkpoint of a fluid case (this is {what})")
    if int(data["fluid_format"]) != FORMAT:
        raise InputError("restart", path, f"a fluid checkpoint of format {FORMAT}")
    return data


def restore(sim, data: dict[str, np.ndarray], path: str = "checkpoint") -> dict[str, float | str]:
    """Put a loaded checkpoint into ``sim`` (a FluidSimulation built from the same case: same
    particles and walls); returns the ``extra`` values given to :func:`save`."""
    st = sim.state
    arrays = {}
    for name, current in vars(st).items():
        if not isinstance(current, np.ndarray):
            continue
        value = data.get(f"state.{name}")
        if value is None or value.shape != current.shape or value.dtype != current.dtype:
            got = None if value is None else (value.shape, str(value.dtype))
            raise InputError(
                "restart",
                path,
                f"a checkpoint of this case (state.{name}: {(current.shape, str(current.dtype))}"
                f", the checkpoint has {got})",
            )
        arrays[name] = np.ascontiguousarray(value)
    nf = sim.model.n_fluid
    # the wall rows never move: a checkpoint of another geometry shows here
    if not np.array_equal(arrays["x"][nf:], st.x[nf:]):
        raise InputError("restart", path, "a checkpoint of this case (the walls differ)")
    missing = [k for k in ("nlist.offsets", "nlist.indices", "nlist.x_built") if k not in data]
    if missing or any(f"scalar.{k}" not in data for k in SCALARS):
        raise InputError("restart", path, f"a complete fluid checkpoint (missing {missing})")
    new = type(st)(**arrays, **{k: cast(data[f"scalar.{k}"]) for k, cast in SCALARS.items()})
    off, ind = data["nlist.offsets"], data["nlist.indices"]
    bad = off.shape != (st.x.shape[0] + 1,) or data["nlist.x_built"].shape != st.x[:nf].shape
    if bad or (ind.size and int(ind.max()) >= st.x.shape[0]):
        raise InputError("restart", path, "a checkpoint of this case (neighbour list)")
    nl = sim.nlist
    nl.offsets, nl.indices = np.ascontiguousarray(off), np.ascontiguousarray(ind)
    nl.set_built(data["nlist.x_built"])
    nl.rebuilds = int(data["nlist.rebuilds"])
    sim.state = new
    if sim.fixed_dt is None:
        sim.dt0 = float(data["dt0"])
    sim._good = new.snapshot()
    extra: dict[str, float | str] = {}
    for key, value in data.items():
        if key.startswith("extra."):
            extra[key[6:]] = str(value) if value.dtype.kind == "U" else float(value)
    return extra
