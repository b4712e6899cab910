"""PNG figures for the validation report (matplotlib, no screen needed)."""

from __future__ import annotations

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .report import CaseResult


def save_figure(fig, path: str, dpi: int = 110) -> str:
    """Lay out ``fig``, write it to ``path`` (PNG; its folder made if needed), close it;
    returns the path."""
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def bar_chart(
    result: CaseResult,
    rows: list[tuple[str, str]],
    reference: float,
    ylabel: str,
    title: str,
    path: str,
    extra_lines: list[tuple[float, str]] = (),
) -> str:
    """Bars of ``result.quantities[name].value`` for (label, name) rows against a reference
    line; rows whose name starts with "paper" are drawn in a second colour."""
    labels = [lab for lab, _ in rows]
    values = [result.quantities[name].value for _, name in rows]
    colours = ["tab:red" if name.startswith("paper") else "tab:blue" for _, name in rows]
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.bar(range(len(rows)), values, color=colours)
    ax.axhline(reference, color="k", ls="--", lw=1, label=f"analytical {reference:.4g}")
    for y, lab in extra_lines:
        ax.axhline(y, color="tab:gray", ls=":", lw=1, label=lab)
    ax.set_xticks(range(len(rows)), labels, rotation=30, ha="right", fontsize=8)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8)
    return save_figure(fig, path)
