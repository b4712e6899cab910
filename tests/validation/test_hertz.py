"""Hertz contact (docs/validation.md §3): the formulas, the finite-element reference for the finite
plate, and fast versions of the `hertz` and `hertz3d` cases with their own tolerances (the
full resolved case is benchmarks/hertz_resolved.py)."""

import functools
import math

import numpy as np
import pytest

from lagfsi.solid.material import STEEL
from lagfsi.validation.hertz import PAPER_DX, hertz, hertz3d
from lagfsi.validation.hertz_theory import (
    boussinesq_axis,
    e_star,
    half_plane_displacement,
    hertz_2d,
    hertz_3d,
    indentation_2d,
    load_2d,
    paper_recipe,
)
from lagfsi.validation.plate_fe import plate_displacement, plate_indentation

ES = e_star(STEEL)


# -- formulas -----------------------------------------------------------------------------------
def test_e_star_and_the_2d_formulas():
    assert ES == pytest.approx(227.4725e9, rel=1e-6)  # docs/validation.md
    a, p0 = hertz_2d(3e6, 2.0, ES)
    assert p0 == pytest.approx(math.sqrt(3e6 * ES / (math.pi * 2.0)))  # = sqrt(P E*/(pi R))
    assert p0 == pytest.approx(a * ES / (2 * 2.0))  # = a E*/(2R)
    for d in (26e-6, 49e-6):
        P = load_2d(d, 2.0, STEEL, 0.08)
        assert indentation_2d(P, 2.0, STEEL, 0.08) == pytest.approx(d, rel=1e-10)


def test_the_papers_recipe_and_its_figures():
    """docs/validation.md: the recipe gives 0.580-0.796 GPa, P = pi a p0/2 = 9.3-17.5 MN/m, and the
    paper's 7.3-10 GPa are 4 pi times larger; a = 10-14 mm is smaller than one particle."""
    lo, hi = paper_recipe(26e-6, 2.0, ES), paper_recipe(49e-6, 2.0, ES)
    assert lo[1] == pytest.approx(0.580e9, rel=2e-3) and hi[1] == pytest.approx(0.796e9, rel=2e-3)
    assert math.pi * lo[0] * lo[1] / 2 == pytest.approx(9.3e6, rel=0.01)
    assert math.pi * hi[0] * hi[1] / 2 == pytest.approx(17.5e6, rel=0.01)
    assert 7.3e9 / lo[1] == pytest.approx(4 * math.pi, rel=0.01)
    assert 10.0e9 / hi[1] == pytest.approx(4 * math.pi, rel=0.01)
    assert 0.010 < lo[0] < hi[0] < 0.014 < PAPER_DX


def test_3d_formulas_and_the_boussinesq_axis_displacement():
    F, R = 2e4, 1.0
    a, d, p0 = hertz_3d(F, R, ES)
    assert F == pytest.approx(4 / 3 * ES * math.sqrt(R) * d**1.5)
    assert p0 == pytest.approx(3 * F / (2 * math.pi * a * a))
    # at the surface the integral is Hertz's own approach a^2/R
    assert boussinesq_axis(F, R, STEEL, 1e-9 * a) == pytest.approx(d, rel=1e-6)
    # far below, the point load's u_z = F (1 + nu)(3 - 2 nu) / (2 pi E z)
    nu, z = STEEL.nu, 100 * a
    point = F * (1 + nu) * (3 - 2 * nu) / (2 * math.pi * STEEL.E * z)
    assert boussinesq_axis(F, R, STEEL, z) == pytest.approx(point, rel=1e-3)


# -- the half-plane field on the truncation boundary ---------------------------------------------
def _hooke_plane_strain(x, depth, P, h=1e-4):
    """Stresses (sxx, syy, sxy) [Pa] of the half-plane field by central differences (step h a)."""
    a, _ = hertz_2d(P, 2.0, ES)
    step = h * a
    E, nu = STEEL.E, STEEL.nu
    lam, G = E * nu / ((1 + nu) * (1 - 2 * nu)), E / (2 * (1 + nu))
    y = -np.asarray(depth)  # up

    def u(dx_, dy_):
        return half_plane_displacement(np.asarray(x) + dx_, -(y + dy_), P, 2.0, STEEL, n=400)

    dudx = (u(step, 0) - u(-step, 0)) / (2 * step)
    dudy = (u(0, step) - u(0, -step)) / (2 * step)
    exx, eyy, exy = dudx[:, 0], dudy[:, 1], 0.5 * (dudx[:, 1] + dudy[:, 0])
    tr = exx + eyy
    return lam * tr + 2 * G * exx, lam * tr + 2 * G * eyy, 2 * G * exy


def test_half_plane_field_gives_johnsons_stresses_on_the_axis():
    """Strains of the superposed Flamant field, through Hooke's law, reproduce Johnson's axis
    stresses under the Hertz pressure (Contact Mechanics eq. 4.49): sigma_z = -p0 a/sqrt(a^2+z^2),
    sigma_x = -(p0/a)[(a^2 + 2z^2)/sqrt(a^2+z^2) - 2z]; and the free surface outside the
    contact carries no traction."""
    P = 3e6
    a, p0 = hertz_2d(P, 2.0, ES)
    z = np.array([0.5, 1.0, 3.0, 10.0]) * a
    sxx, syy, sxy = _hooke_plane_strain(np.zeros_like(z), z, P)
    root = np.sqrt(a * a + z * z)
    assert syy / p0 == pytest.approx(-a / root, abs=2e-5)
    assert sxx / p0 == pytest.approx(-((a * a + 2 * z * z) / root - 2 * z) / a, abs=2e-5)
    assert np.abs(sxy / p0).max() < 1e-6
    # just below the free surface at |x| = 2a, 5a: sigma_yy and sigma_xy vanish
    xs = np.array([2.0, -2.0, 5.0]) * a
    _, syy, sxy = _hooke_plane_strain(xs, np.full(3, 1e-3 * a), P, h=1e-5)
    assert np.abs(syy / p0).max() < 2e-3 and np.abs(sxy / p0).max() < 2e-3


def test_half_plane_field_surface_and_approach():
    """Outside the contact the surface moves toward the load by (1 - 2nu)(1 + nu) P/(2E)
    (Johnson eq. 2.21); the approach between the surface centre and the axis point at depth h
    is the log formula of docs/validation.md §3 (to O(a^2/h^2) and the quadrature of the log)."""
    P = 3e6
    a, _ = hertz_2d(P, 2.0, ES)
    nu = STEEL.nu
    u = half_plane_displacement(np.array([2 * a, -5 * a]), np.zeros(2), P, 2.0, STEEL)
    shift = (1 - 2 * nu) * (1 + nu) * P / (2 * STEEL.E)
    assert u[:, 0] == pytest.approx([-shift, shift], rel=1e-9)
    for h in (10 * a, 30 * a):
        u = half_plane_displacement(np.zeros(2), np.array([0.0, h]), P, 2.0, STEEL, n=4000)
        assert u[1, 1] - u[0, 1] == pytest.approx(indentation_2d(P, 2.0, STEEL, h), rel=2e-3)


# -- the finite-element reference ---------------------------------------------------------------
def test_fe_reproduces_the_half_plane_approach_on_a_large_domain():
    """Over 200 a the FE's approach between the surface and the axis point at depth 10 a is the
    log formula's, within 1 %: the formula is right for a half-plane."""
    a = 6e-3
    p0 = a * ES / (2 * 2.0)
    P = math.pi * a * p0 / 2
    x, y, u = plate_displacement(200 * a, 200 * a, a, p0, STEEL.E, STEEL.nu, a / 10)
    i, j = int(np.argmin(np.abs(x))), int(np.argmin(np.abs(y + 10 * a)))
    approach = -(u[i, -1, 1] - u[i, j, 1])
    assert approach == pytest.approx(indentation_2d(P, 2.0, STEEL, -y[j]), rel=0.01)


def test_a_plate_on_a_fixed_base_is_not_the_half_plane():
    """The reason the Hertz case reports d against the FE of its own plate as well: 10 a deep
    on a fixed base, 20 a wide with free sides, d is 8 % above the log formula."""
    a = 6e-3
    p0 = a * ES / (2 * 2.0)
    P = math.pi * a * p0 / 2
    d_fe = plate_indentation(10 * a, 10 * a, a, p0, STEEL.E, STEEL.nu, a / 10)
    ratio = d_fe / indentation_2d(P, 2.0, STEEL, 10 * a)
    assert 1.06 < ratio < 1.10
    finer = plate_indentation(10 * a, 10 * a, a, p0, STEEL.E, STEEL.nu, a / 20)
    assert finer == pytest.approx(d_fe, rel=2e-3)  # the FE is converged


# -- the cases, fast versions -------------------------------------------------------------------
@functools.cache
def _hertz():
    return hertz(quick=True)


@pytest.mark.parametrize("d", ["26um", "49um"])
@pytest.mark.parametrize("quantity", ["p0", "a", "profile_rms", "d_vs_log"])
def test_resolved_hertz_quick_meets_its_targets(d, quantity):
    """2a ~ 10 dx (half the full case's resolution) in the half-plane window: p0, a, the
    profile and d against the log formula within the issue's 5 % (measured here: 1.0 %, 3.2 %,
    2.9 %, 1.1 %)."""
    q = _hertz().quantities[f"resolved.d={d}.{quantity}"]
    assert q.tolerance == 0.05
    assert q.rel_error <= q.tolerance, f"{quantity}: {q.value} vs {q.reference} ({q.note})"


def test_half_plane_window_boundary_is_consistent_with_the_measured_load():
    setup = _hertz().parameters["resolved_setup"]
    assert all(n <= 4 for n in setup["boundary_rounds"])
    assert all(abs(m) <= 1e-4 for m in setup["boundary_load_mismatch"])


def test_fixed_base_plate_matches_its_fe_solution_not_the_half_plane_formula():
    """On a fixed base the particle plate's d matches the FE of the same plate (measured 0.8 %),
    and both sit ~7 % above the half-plane formula: that formula is not a fixed plate's."""
    r = _hertz().quantities
    fe, log = r["fixed_base.d=26um.d_vs_fe"], r["fixed_base.d=26um.d_vs_log"]
    assert fe.tolerance == 0.05 and fe.rel_error <= fe.tolerance, fe
    assert fe.reference / log.reference > 1.05


def test_paper_setup_one_particle_carries_the_load_and_the_figures_are_not_hertz():
    r = _hertz().quantities
    for d in ("26um", "49um"):
        a = r[f"paper_setup.d={d}.a"]
        assert a.value == pytest.approx(PAPER_DX / 2)  # one particle in contact
        assert a.reference < PAPER_DX / 20  # Hertz's a at the model's load: ~5-7 mm
        p0 = r[f"paper_setup.d={d}.p0"]
        assert p0.value < 0.1 * p0.reference  # P / dx is far below Hertz's peak pressure
        assert r[f"paper_setup.d={d}.particle_disk.P"].rel_error < 1e-6
        paper = r[f"paper.d={d}.p0"]
        assert paper.value / paper.reference == pytest.approx(4 * math.pi, rel=0.01)
        assert r[f"paper.d={d}.p0_vs_hertz"].rel_error > 10  # the paper's GPa are not Hertz's
        assert r[f"paper.d={d}.a_geometric"].value < PAPER_DX


def test_penalty_stiffness_effect_is_small_at_the_default():
    r = _hertz().quantities
    assert r["kappa=10.P"].rel_error < 0.01 and r["kappa=10.a_fit"].rel_error < 0.01
    assert r["kappa=1.P"].rel_error > r["kappa=10.P"].rel_error
    # penetration scales as 1 / kappa and stays a small fraction of d
    pen = [r[f"kappa={k}.penetration_d"].value for k in ("1", "10", "100")]
    assert pen[0] / pen[1] == pytest.approx(10, rel=0.1) and pen[1] < 0.01


def test_hertz3d_quick_load_within_ten_percent():
    r = hertz3d(quick=True)
    (name,) = [k for k in r.quantities if k.endswith(".F")]
    q = r.quantities[name]
    assert q.tolerance == 0.10 and q.rel_error <= q.tolerance, q
    # the uncorrected far-field Hertz is far off for a base 5 a below: the correction matters
    assert r.quantities[name + "_far"].rel_error > 0.10


def test_hertz_figure_is_written(tmp_path):
    from lagfsi.validation.hertz import paper_study, resolved_study
    from lagfsi.validation.hertz_plot import plot_fig3

    paper = paper_study((26e-6,))
    resolved = resolved_study((26e-6,), across=5.0, fe=False)
    path = plot_fig3(paper, paper, resolved, str(tmp_path / "fig3.png"))
    with open(path, "rb") as fh:
        assert fh.read(8) == b"\x89PNG\r\n\x1a\n"
