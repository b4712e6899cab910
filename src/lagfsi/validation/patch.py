"""Patch test: an affine displacement on the boundary layer of a block, the interior free.

The exact solution is the affine field everywhere, with uniform stress: Hooke's
sigma = lambda tr(eps) I + 2 G eps (eps = sym(grad u); lambda* in plane stress) for the
"linear" strain option, and the St Venant-Kirchhoff sigma = F S F^T / J for "svk". A correct
method returns the interior to that stress to solver tolerance (target 1e-6 relative), for
any nu: the test that pair springs fail (docs/validation.md §1).

The boundary layer is 2 * reach lattice layers deep (reach = how far a bond family reaches):
a free particle's force involves its neighbours' families, so the free particles must not
see a neighbour whose own family is cut by the surface. This is the meshfree analogue of
prescribing every node on the patch boundary.
"""

from __future__ import annotations

import time

import numpy as np

from ..case import Case
from ..solid import ElasticSolid, Simulation, SolidOptions, stress
from .cases import data as builtin_case_dict
from .report import CaseResult

MODES = ("3d", "strain", "stress")
NUS = (0.0, 0.25, 0.3, 0.45)
#: A general displacement gradient (stretch, shear and rotation), scaled to |grad u| ~ 1e-4.
GRAD_U = 1e-4 * np.array([[1.0, 0.4, -0.3], [-0.2, -0.6, 0.5], [0.7, 0.1, 0.8]])


def exact_stress(grad_u: np.ndarray, lam: float, G: float, strain: str, plane: str) -> np.ndarray:
    """Exact Cauchy stress (3, 3) [Pa] of a homogeneous displacement gradient (d, d)."""
    d = grad_u.shape[0]
    out = np.zeros((3, 3))
    if strain == "linear":
        eps = 0.5 * (grad_u + grad_u.T)
        out[:d, :d] = lam * np.trace(eps) * np.eye(d) + 2 * G * eps
        if plane == "strain":
            out[2, 2] = lam * np.trace(eps)
        return out
    F = np.eye(d) + grad_u
    E = 0.5 * (F.T @ F - np.eye(d))
    S = lam * np.trace(E) * np.eye(d) + 2 * G * E
    J = np.linalg.det(F)
    out[:d, :d] = F @ S @ F.T / J
    if plane == "strain":
        out[2, 2] = lam * np.trace(E) / J
    return out


def patch_run(
    plane: str,
    nu: float,
    strain: str = "linear",
    options: SolidOptions | None = None,
    tol: float = 1e-12,
    solver: str = "newton",
) -> dict:
    """Solve one patch test; return the worst interior stress error relative to |sigma_exact|."""
    dim = 3 if plane == "3d" else 2
    opts = options or SolidOptions(strain=strain)
    d = builtin_case_dict("patch")
    dx = d["simulation"]["dx"]
    material = ElasticSolid(E=200e9, nu=nu, rho=7800.0, name=f"nu={nu}")
    reach = int(np.ceil(opts.horizon_dx - 1e-9)) - 1
    depth = 2 * reach
    n = 2 * depth + (4 if dim == 3 else 6)
    grad = GRAD_U[:dim, :dim]
    lo, hi = depth * dx, (n - depth) * dx  # between lattice layers: no centre on them
    d["simulation"].update(dim=dim, plane="strain" if plane == "3d" else plane, tol=tol)
    d["solid"] = dict(vars(opts))
    d["materials"] = {"solid": {"E": material.E, "nu": nu, "rho": material.rho}}
    d["bodies"][0]["shape"] = {"type": "box", "counts": [n] * dim}
    d["regions"][0].update(lower=[lo] * dim, upper=[hi] * dim)
    d["conditions"][0]["gradient"] = grad.tolist()
    model = Case.from_dict(d).build()
    sim = Simulation(model, log=None)
    info = sim.solve_static(tol=tol, solver=solver)

    def on_boundary(X):
        return ~np.all((X >= lo) & (X <= hi), axis=1)

    sig = stress(model, sim.state)
    lam = material.lam_for(model.plane)
    ref = exact_stress(grad, lam, material.G, opts.strain, model.plane)
    interior = ~on_boundary(model.X)
    err = np.max(np.abs(sig[interior] - ref), axis=(1, 2)) / np.max(np.abs(ref))
    u_err = np.max(np.abs(sim.state.u[interior] - model.X[interior] @ grad.T)) / (
        np.abs(grad).max() * n * dx
    )
    return {
        "error": float(err.max()),
        "u_error": float(u_err),
        "iterations": info.iterations,
        "solver": info.solver,
        "converged": info.converged,
        "n_interior": int(interior.sum()),
        "n": model.n,
    }


def patch() -> CaseResult:
    """Patch test in 3-D, plane strain and plane stress for nu in {0, 0.25, 0.3, 0.45}."""
    t0 = time.perf_counter()
    res = CaseResult("patch")
    res.parameters = {
        "grad_u": GRAD_U.tolist(),
        "modes": list(MODES),
        "nu": list(NUS),
        "E": 200e9,
        "solid": vars(SolidOptions()),
        "strain_laws": ["linear", "svk"],
        "static_solver": "newton",
    }
    for plane in MODES:
        for nu in NUS:
            for strain in ("linear", "svk"):
                r = patch_run(plane, nu, strain)
                law = "Hooke" if strain == "linear" else "St Venant-Kirchhoff"
                res.add(
                    f"{plane}.nu={nu}.{strain}",
                    r["error"],
                    0.0,
                    1e-6,
                    f"max interior |sigma - sigma_exact| / |sigma_exact| against exact {law} "
                    f"({r['n_interior']} of {r['n']} particles free, {r['iterations']} iterations)",
                )
    res.wall_time_s = time.perf_counter() - t0
    return res
