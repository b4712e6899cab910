"""The Hertz case's figure, like the seed paper's Fig. 3: load and peak pressure against the
indentation (model, Hertz, the paper's figures), and the resolved pressure profile."""

from __future__ import annotations

import os

import numpy as np

from ..solid import STEEL
from .hertz_theory import PAPER_FIGURES, R_PAPER, e_star, paper_recipe


def plot_fig3(paper: dict, paper_p: dict, resolved: dict, path: str) -> str:
    """Write the PNG to ``path``: (a) load P, (b) peak pressure against d for the paper's
    set-up (analytic and 25-particle disk), the resolved set-up, Hertz and the paper's own
    figures; (c) the resolved p(x)/p0 against sqrt(1 - x^2/a^2) at the largest d."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    Es = e_star(STEEL)
    fig, (ax1, ax2, ax3) = plt.subplots(1, 3, figsize=(15, 4.4))
    for study, label, mk in ((paper, "paper set-up", "o"), (resolved, "resolved", "s")):
        rows = study["rows"]
        d = np.array([r["d"] for r in rows]) * 1e6
        ax1.plot(d, [r["P"] for r in rows], mk, label=f"model, {label}")
        ax1.plot(
            d, [r["P_log"] for r in rows], "x--", lw=1, label=f"Hertz P(d), log formula, {label}"
        )
        ax2.plot(d, [r["p_peak"] for r in rows], mk, label=f"model, {label}")
        ax2.plot(
            d,
            [r["p0_hertz"] for r in rows],
            "x--",
            lw=1,
            label=f"Hertz p0 at the model's P, {label}",
        )
    d = np.array([r["d"] for r in paper_p["rows"]]) * 1e6
    ax1.plot(
        d, [r["P"] for r in paper_p["rows"]], "+", ms=10, label="model, paper's 25-particle disk"
    )
    dp = sorted(PAPER_FIGURES)
    ax1.plot([x * 1e6 for x in dp], [PAPER_FIGURES[x][0] for x in dp], "r*", ms=10,
             label="paper (as printed, kN)")  # fmt: skip
    ax2.plot([x * 1e6 for x in dp], [PAPER_FIGURES[x][1] for x in dp], "r*", ms=10, label="paper")
    dd = np.linspace(26, 49, 50)
    ax2.plot(dd, [paper_recipe(x * 1e-6, R_PAPER, Es)[1] for x in dd], "r:", lw=1,
             label="paper's recipe a E'/(2R)")  # fmt: skip
    for ax, ylab in ((ax1, "load P [N per m depth]"), (ax2, "peak pressure [Pa]")):
        ax.set_yscale("log")
        ax.set_xlabel("indentation d [um]")
        ax.set_ylabel(ylab)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    row = resolved["rows"][-1]
    x, p = row["profile"]
    xs = np.linspace(-1.5, 1.5, 301)
    ax3.plot(xs, np.sqrt(np.clip(1 - xs**2, 0, None)), "k-", lw=1, label="Hertz at the model's P")
    ax3.plot(x / row["a_hertz"], p / row["p0_hertz"], "s", ms=4,
             label=f"model, d = {row['d'] * 1e6:.0f} um, 2a = {2 * row['a_hertz'] / row['dx']:.1f} dx")  # fmt: skip
    ax3.set_xlabel("x / a (Hertz)")
    ax3.set_ylabel("p / p0 (Hertz)")
    ax3.grid(True, alpha=0.3)
    ax3.legend(fontsize=7)
    ax1.set_title("(a) load", fontsize=10)
    ax2.set_title("(b) peak pressure", fontsize=10)
    ax3.set_title("(c) pressure profile, resolved set-up", fontsize=10)
    fig.suptitle(
        "Rigid disk R = 2 m on a steel plate (plane strain), cf. the seed's Fig. 3", fontsize=10
    )
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
