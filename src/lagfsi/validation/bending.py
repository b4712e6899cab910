"""Bending at a few particles through the thickness (docs/validation.md §10).

1. **Quadratic patch test.** A pure-bending displacement plus an affine one,

       u_x = -k x y,  u_y = k (x^2 + nu' (y^2 - z^2)) / 2,  u_z = k nu' y z  (3-D; 2-D: no z),

   nu' = nu (3-D, plane stress) or nu / (1 - nu) (plane strain), is an equilibrium field of
   linear elasticity with a stress that varies linearly (sigma_xx = -E' k y, the rest 0 but
   the affine part's). *Enclosed*: bending plus an affine field on the boundary layers of a
   block (2 x the family's reach deep, as in the affine patch test), the interior free.
   *Free surfaces*: pure bending on 4 layers at each end of a beam, its sides free (they are
   traction-free in the exact solution), so the free particles include surface ones. An
   order-2 solid returns the exact stress to solver tolerance (target 1e-8 relative) in both,
   2-D and 3-D; the order-1 solid is shown beside it (not judged).
2. **Cantilever.** A steel cantilever, plane stress, L = 10 H, clamped at the face of two held
   layers, a tip load P: its tip deflection against Timoshenko's, w = P a^3 / (3 E I) +
   P a / (k G A), k = 5/6, a the load's distance from the clamp's face. Targets (order 2):
   3 % at 4 particles across, 1 % at 8, 0.5 % at 16; order 1 beside it; the observed order
   of convergence by Richardson's estimate from successive resolutions.
"""

from __future__ import annotations

import dataclasses
import os
import time

import numpy as np

from ..core import Region, face_region
from ..solid import (
    Displacement,
    ElasticSolid,
    ModelBuilder,
    Simulation,
    SolidOptions,
    Traction,
    fixed,
    stress,
)
from .report import CaseResult

#: The order-2 solid as this case runs it (its horizon reaches two layers).
ORDER2 = SolidOptions(order=2, horizon_dx=2.01)
ORDER1 = SolidOptions()
STEEL = ElasticSolid(E=200e9, nu=0.3, rho=7800.0, name="steel")
#: Curvature [1/m] and affine gradient of the patch field (|grad u| ~ 1e-4 over the block).
KAPPA = 1e-3
GRAD_U = 1e-4 * np.array([[1.0, 0.4, -0.3], [-0.2, -0.6, 0.5], [0.7, 0.1, 0.8]])
#: The cantilever's depth H [m], length / H, tip load P [N per m of thickness].
DEPTH, SLENDERNESS, LOAD = 0.02, 10, 1e3
TARGETS = {4: 0.03, 8: 0.01, 16: 0.005}


def _nu_eff(nu: float, plane: str) -> float:
    return nu / (1 - nu) if plane == "strain" else nu


def bending_field(
    X: np.ndarray, plane: str, nu: float, affine: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The patch field (module docstring) plus ``affine`` (dim, dim) . X at X (n, dim) [m]:
    u (n, dim) [m] and its gradient (n, dim, dim)."""
    n, dim = X.shape
    k, nv = KAPPA, _nu_eff(nu, plane)
    x, y = X[:, 0], X[:, 1]
    z = X[:, 2] if dim == 3 else np.zeros(n)
    u = np.zeros((n, 3))
    u[:, 0] = -k * x * y
    u[:, 1] = 0.5 * k * (x**2 + nv * (y**2 - z**2))
    u[:, 2] = k * nv * y * z
    g = np.zeros((n, 3, 3))
    g[:, 0, 0], g[:, 0, 1] = -k * y, -k * x
    g[:, 1, 0], g[:, 1, 1], g[:, 1, 2] = k * x, k * nv * y, -k * nv * z
    g[:, 2, 1], g[:, 2, 2] = k * nv * z, k * nv * y
    return u[:, :dim] + X @ affine.T, g[:, :dim, :dim] + affine


def quadratic_patch_run(
    plane: str, nu: float, options: SolidOptions = ORDER2, free_surfaces: bool = False
) -> dict:
    """Solve one quadratic patch test (linear strain law); the worst free particle's stress
    error relative to the largest exact stress there. ``free_surfaces``: a beam 16 x 6 (x 6)
    with the pure-bending field (no affine part: its sides are then traction-free) imposed on
    4 layers at each end only, its sides free; else a block with the field (bending plus
    affine) on all its boundary layers."""
    dim = 3 if plane == "3d" else 2
    opts = dataclasses.replace(options, strain="linear")
    dx = 0.01
    reach = int(np.ceil(opts.horizon_dx - 1e-9)) - 1
    if free_surfaces:
        counts = (16,) + (6,) * (dim - 1)
        affine = np.zeros((dim, dim))
    else:
        counts = (4 * reach + (4 if dim == 3 else 6),) * dim
        affine = GRAD_U[:dim, :dim]
    half = 0.5 * dx * np.array(counts, float)
    # the free part: between lattice layers (no centre on its bounds), 2 x reach from the
    # prescribed faces (4 layers in the free-surface beam, for either order)
    depth = 4 if free_surfaces else 2 * reach
    lo, hi = depth * dx - half, half - depth * dx
    if free_surfaces:
        lo[1:], hi[1:] = -half[1:] - dx, half[1:] + dx

    def prescribed(X):
        return ~np.all((X >= lo) & (X <= hi), axis=1)

    def field(X):
        return bending_field(X, plane, nu, affine)

    mat = ElasticSolid(E=STEEL.E, nu=nu, rho=STEEL.rho, name=f"nu={nu}")
    b = ModelBuilder(dim, dx, plane="strain" if plane == "3d" else plane)
    b.add_box("block", counts, mat, origin=tuple(-half))
    b.add(Displacement(Region("boundary", prescribed), lambda X: field(X)[0]))
    model = b.build(opts)
    sim = Simulation(model, log=None)
    info = sim.solve_static(tol=1e-13, solver="newton")
    free = ~prescribed(model.X)
    g = field(model.X[free])[1]
    eps = 0.5 * (g + np.swapaxes(g, 1, 2))
    lam, G = mat.lam_for(model.plane), mat.G
    tr = np.einsum("nii->n", eps)
    ref = np.zeros((eps.shape[0], 3, 3))
    ref[:, :dim, :dim] = 2 * G * eps + (lam * tr)[:, None, None] * np.eye(dim)
    if model.plane == "strain":
        ref[:, 2, 2] = lam * tr
    sig = stress(model, sim.state)[free]
    return {
        "error": float(np.abs(sig - ref).max() / np.abs(ref).max()),
        "converged": info.converged,
        "n_free": int(free.sum()),
        "n": model.n,
    }


def timoshenko_tip(a: float, depth: float, mat: ElasticSolid = STEEL, load: float = LOAD) -> float:
    """Timoshenko's deflection [m] under a load P [N/m] at distance a [m] from a clamp, plane
    stress, per unit thickness: P a^3 / (3 E I) + P a / (k G A), I = H^3/12, A = H, k = 5/6."""
    inertia = depth**3 / 12
    return load * a**3 / (3 * mat.E * inertia) + load * a / (5 / 6 * mat.G * depth)


def cantilever_run(n: int, options: SolidOptions = ORDER2) -> dict:
    """The cantilever (module docstring) at ``n`` particles across, solved by Newton: tip
    deflection [m] (the tip column's mean), Timoshenko's at the load's position, the error."""
    dx = DEPTH / n
    b = ModelBuilder(2, dx, plane="stress")
    b.add_box("beam", (SLENDERNESS * n + 2, n), STEEL, origin=(-2 * dx, 0.0))
    b.add(fixed(face_region("clamp", 0, "min", 2, dx), 2, at="face"))
    b.add(Traction(face_region("tip", 0, "max", 1, dx), (0.0, -LOAD / DEPTH), total_area=DEPTH))
    model = b.build(options)
    sim = Simulation(model, log=None)
    t0 = time.perf_counter()
    info = sim.solve_static(tol=1e-9, solver="newton")  # round-off floor ~1e-10 at 16 across
    tip = model.regions["tip"]
    w = -float(sim.state.u[tip, 1].mean())
    ref = timoshenko_tip(float(model.X[tip, 0].mean()), DEPTH)
    return {
        "w": w, "reference": ref, "error": w / ref - 1, "converged": info.converged,
        "iterations": info.iterations, "seconds": time.perf_counter() - t0, "n": model.n,
    }  # fmt: skip


def richardson_order(w: list[float]) -> float:
    """Observed order from three resolutions halving dx: log2(|w1 - w2| / |w2 - w3|)."""
    return float(np.log2(abs(w[0] - w[1]) / abs(w[1] - w[2])))


def bending(out_dir: str | None = None) -> CaseResult:
    """The case (module docstring). With ``out_dir``: bending_cantilever.png there."""
    t0 = time.perf_counter()
    res = CaseResult("bending")
    res.parameters = {
        "order2": vars(ORDER2), "kappa": KAPPA, "grad_u": GRAD_U.tolist(), "E": STEEL.E,
        "nu": STEEL.nu, "depth": DEPTH, "slenderness": SLENDERNESS, "load": LOAD,
        "clamp": "fixed at the face of two held layers", "static_solver": "newton",
    }  # fmt: skip
    for plane in ("3d", "strain", "stress"):
        for free, what in ((False, "enclosed"), (True, "free_surfaces")):
            for nu in (0.0, 0.3, 0.45):
                r = quadratic_patch_run(plane, nu, free_surfaces=free)
                res.add(
                    f"quadratic_patch.{what}.{plane}.nu={nu}", r["error"], 0.0, 1e-8,
                    f"order 2: max |sigma - sigma_exact| / max |sigma_exact| over the "
                    f"{r['n_free']} free of {r['n']} particles, linearly varying stress",
                )  # fmt: skip
            r = quadratic_patch_run(plane, 0.3, ORDER1, free_surfaces=free)
            res.add(
                f"quadratic_patch.{what}.{plane}.nu=0.3.order1", r["error"], 0.0, None,
                "order 1 beside it (not judged: exact for affine fields only; in a symmetric "
                "interior family the quadratic part cancels)",
            )  # fmt: skip
    sweep = {1: [], 2: []}
    sizes = (4, 8, 16, 32)
    for order, opts in ((2, ORDER2), (1, ORDER1)):
        for n in sizes:
            r = cantilever_run(n, opts)
            sweep[order].append(r)
            tol = TARGETS.get(n) if order == 2 else None
            res.add(
                f"cantilever.order{order}.n={n}.tip", r["w"], r["reference"], tol,
                f"tip deflection vs Timoshenko, {n} across ({r['n']} particles, Newton "
                f"{r['iterations']} iterations, {r['seconds']:.1f} s)",
            )  # fmt: skip
        for first in (0, 1):
            w = [r["w"] for r in sweep[order][first : first + 3]]
            ns = sizes[first : first + 3]
            res.add(
                f"cantilever.order{order}.observed_order.{ns[0]}-{ns[2]}",
                richardson_order(w), 0.0, None,
                "Richardson's estimate log2(|w1 - w2| / |w2 - w3|) over n = "
                f"{', '.join(map(str, ns))}",
            )  # fmt: skip
    if out_dir is not None:
        res.figures.append(plot_cantilever(sizes, sweep, os.path.join(out_dir, "bending.png")))
    res.wall_time_s = time.perf_counter() - t0
    return res


def plot_cantilever(sizes, sweep: dict, path: str) -> str:
    """|tip error| vs particles across, order 1 and order 2, with the targets."""
    import matplotlib.pyplot as plt
    from matplotlib.ticker import NullLocator

    from .plots import save_figure

    fig, ax = plt.subplots(figsize=(5.5, 4))
    for order, style in ((1, "s--"), (2, "o-")):
        err = [100 * abs(r["error"]) for r in sweep[order]]
        ax.loglog(sizes, err, style, label=f"order {order}")
    ax.loglog(list(TARGETS), [100 * t for t in TARGETS.values()], "k_", ms=14, mew=2,
              label="target (order 2)")  # fmt: skip
    ax.set_xlabel("particles through the thickness")
    ax.set_ylabel("|tip deflection error| vs Timoshenko [%]")
    ax.set_title("Cantilever, L = 10 H, plane stress, clamp at the face")
    ax.xaxis.set_minor_locator(NullLocator())
    ax.set_xticks(sizes, [str(s) for s in sizes])
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    return save_figure(fig, path)
