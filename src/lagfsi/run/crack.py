"""The crack columns of a run with a breakable material (a solid case's or a coupled one's):
broken bonds, the largest damage, the crack tip, its length and speed, and the broken-bond
log ``broken_bonds.csv`` (docs/outputs.md)."""

from __future__ import annotations

import numpy as np

from ..io import write_text_atomic
from ..solid import Model, Precrack, State, broken_bond_log, crack_tip, damage


def write_broken_bonds(path: str, log: dict[str, np.ndarray]) -> None:
    """The broken-bond log (:func:`~lagfsi.solid.broken_bond_log`, docs/outputs.md) as CSV,
    atomically: time [s], the two particles, the bond's reference midpoint [m]."""
    axes = "xyz"[: log["x"].shape[1]]
    lines = ["time_s,i,j," + ",".join(f"{a}_m" for a in axes)]
    for t, i, j, x in zip(log["t"], log["i"], log["j"], log["x"], strict=True):
        lines.append(f"{t:.17g},{i},{j}," + ",".join(f"{v:.17g}" for v in x))
    write_text_atomic(path, "\n".join(lines) + "\n")


class CrackSeries:
    """The crack columns of ``model`` (none unless a material can break) from the case's
    ``precracks`` (their specs: the crack tip is measured from them), written into
    ``out_dir``. The crack speed [m/s] is the change of length since the last row, so the
    last row's (time, length) travels in checkpoints (:meth:`extra`)."""

    def __init__(self, model: Model, precracks: list, out_dir: str) -> None:
        self.model, self.out_dir = model, out_dir
        self.cracks = [Precrack(tuple(map(tuple, c.points))) for c in precracks]
        self.columns: list[str] = []
        self.prev = (0.0, 0.0)  # (t [s], length [m]) at the last row
        if model.breakable:
            axes = "xyz"[: model.dim]
            self.columns = ["broken_bonds", "damage_max"]
            self.columns += [f"crack_tip_{a}_m" for a in axes]
            self.columns += ["crack_length_m", "crack_speed_m_s"]
            start = broken_bond_log(model, np.zeros(0))
            self.prev = (0.0, crack_tip(model, start, self.cracks)[1])

    def row(self, state: State, family) -> list[float]:
        """Broken bonds (pairs), the largest damage, the crack tip [m], length [m] and speed
        [m/s] at ``state`` (``family``: its intact bonds); writes the broken-bond log too."""
        if not self.columns:
            return []
        m = self.model
        log = broken_bond_log(m, state.bond_broken_t)
        write_broken_bonds(f"{self.out_dir}/broken_bonds.csv", log)
        tip, length = crack_tip(m, log, self.cracks)
        t0, l0 = self.prev
        speed = (length - l0) / (state.t - t0) if state.t > t0 else 0.0
        self.prev = (state.t, length)
        return [len(log["t"]), float(damage(m, family).max()), *tip.tolist(), length, speed]

    def extra(self) -> dict[str, float | str]:
        if not self.columns:
            return {}
        return {"crack_prev_t": self.prev[0], "crack_prev_length": self.prev[1]}

    def restore_extra(self, extra: dict[str, float | str]) -> None:
        t = float(extra.get("crack_prev_t", 0.0))
        self.prev = (t, float(extra.get("crack_prev_length", 0.0)))
