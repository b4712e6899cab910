"""Checkpoints: the whole state of a run in one ``.npz`` file, written atomically.

A checkpoint holds the arrays a simulation gives (``sim.checkpoint()``: its state, neighbour
lists and steps, enough to continue bit for bit with ``sim.restore(data)``), which physics
wrote it (a solid, fluid or coupled run refuses another's), the case text it came from, and a
few values of the run loop (``extra``: e.g. the next frame time). Physics-agnostic: the
simulations say what goes in.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from .atomic import atomic_path

FORMAT = 2
PHYSICS_WORDS = {"solid": "a solid case's", "fluid": "a fluid case's", "fsi": "a coupled case's"}


def save(
    path: str,
    physics: str,
    data: dict[str, np.ndarray],
    case_text: str = "",
    extra: dict[str, float | str] | None = None,
) -> None:
    """Write ``data`` (arrays, from ``sim.checkpoint()``) of a ``physics`` run to ``path``
    atomically, with the case text and the run loop's ``extra`` values (numbers or strings)."""
    out: dict[str, np.ndarray] = {
        "lagfsi_checkpoint": np.array(FORMAT),
        "physics": np.array(physics),
        "case_text": np.array(case_text),
    }
    for k, v in data.items():
        out[f"data.{k}"] = np.asarray(v)
    for k, v in (extra or {}).items():
        out[f"extra.{k}"] = np.array(v)
    with atomic_path(path, suffix=".npz") as tmp, open(tmp, "wb") as fh:
        np.savez(fh, **out)


def load(path: str, physics: str) -> tuple[dict[str, np.ndarray], dict[str, float | str], str]:
    """(data, extra, case text) of the checkpoint at ``path``; InputError (field ``restart``)
    if it is not a lagfsi checkpoint or not one of a ``physics`` run."""
    try:
        with np.load(path, allow_pickle=False) as f:
            raw = {k: f[k] for k in f.files}
    except (OSError, ValueError, EOFError) as exc:
        raise InputError("restart", path, f"a lagfsi checkpoint file (.npz) ({exc})") from None
    if "lagfsi_checkpoint" not in raw:
        raise InputError("restart", path, "a lagfsi checkpoint file (.npz) (this is not one)")
    if int(raw["lagfsi_checkpoint"]) != FORMAT:
        raise InputError("restart", path, f"a checkpoint of format {FORMAT}")
    kind = str(raw["physics"])
    if kind != physics:
        raise InputError(
            "restart",
            path,
            f"a checkpoint of {PHYSICS_WORDS[physics][:-2]} (this is {PHYSICS_WORDS.get(kind, kind)} "
            "checkpoint)",
        )
    data = {k[5:]: v for k, v in raw.items() if k.startswith("data.")}
    extra: dict[str, float | str] = {}
    for key, value in raw.items():
        if key.startswith("extra."):
            extra[key[6:]] = str(value) if value.dtype.kind == "U" else float(value)
    return data, extra, str(raw["case_text"])
