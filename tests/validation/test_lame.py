"""The Lamé ring and the water-filled vessel (docs/validation.md §4–5): the formulas against the
printed reference numbers and against independent properties (equilibrium, Hooke's law and
compatibility, boundary values, a 50-digit root), the paper's vessel geometry in both layouts
(lattice and polar), the arc-share pressure load, the particle ring against Lamé (polar: judged;
lattice: reported), and a finite-element model of the lattice's staircase body."""

import functools
import math
from decimal import Decimal, localcontext

import numpy as np
import pytest

import lagfsi as lf
from lagfsi.core.geometry import Disk, fill
from lagfsi.errors import InputError
from lagfsi.validation.lame import (
    inner_surface,
    lame,
    paper_vessel,
    polar_layers,
    pressure_forces,
    ring_builder,
    ring_compliance,
    vessel_equilibrium,
    vessel_points,
    vessel_ring,
)

DX = 0.0234
A, B = 20 * DX, 25 * DX
E, NU = lf.STEEL.E, lf.STEEL.nu
K_WATER = 2.15e9


def assert_printed(value: float, text: str) -> None:
    """``value`` rounds to ``text`` as printed: within half a unit of its last digit."""
    ref = Decimal(text)
    half_unit = Decimal(1).scaleb(ref.as_tuple().exponent) / 2
    assert abs(Decimal(float(value)) - ref) <= half_unit * (1 + Decimal("1e-9")), (value, text)


# --- the formulas against docs/validation.md §4 ---------------------------------------------------


@pytest.mark.parametrize("plane", ["strain", "stress"])
def test_hoop_stress_factors(plane):
    s = lame(np.array([A, B]), A, B, 1.0, E, NU, plane)["sigma_theta"]
    assert_printed(s[0], "4.5556")
    assert_printed(s[1], "3.5556")


@pytest.mark.parametrize(
    "plane,r,p,printed",
    [
        ("strain", A, 10e6, "1.02543e-4"),
        ("strain", B, 10e6, "9.14396e-5"),
        ("stress", A, 10e6, "1.09778e-4"),
        ("strain", A, 101325.0, "1.0390e-6"),
    ],
)
def test_displacements(plane, r, p, printed):
    assert_printed(lame(r, A, B, p, E, NU, plane)["u"], printed)


def _central_difference(key: str, r: np.ndarray, p: float, plane: str) -> np.ndarray:
    """d lame(r)[key] / dr by central differences of step 1e-5 a."""
    h = 1e-5 * A
    up, down = lame(r + h, A, B, p, E, NU, plane), lame(r - h, A, B, p, E, NU, plane)
    return (up[key] - down[key]) / (2 * h)


@pytest.mark.parametrize("plane", ["strain", "stress"])
def test_boundary_values_and_equilibrium(plane):
    """sigma_r(a) = -p, sigma_r(b) = 0, and d sigma_r/dr + (sigma_r - sigma_theta)/r = 0 by
    central differences (error O(h^2) ~ 1e-10 of p)."""
    p = 7e6
    s = lame(np.array([A, B]), A, B, p, E, NU, plane)["sigma_r"]
    assert s[0] == pytest.approx(-p, rel=1e-14) and abs(s[1]) < 1e-8 * p
    r = np.linspace(A, B, 9)
    d_sr = _central_difference("sigma_r", r, p, plane)
    sol = lame(r, A, B, p, E, NU, plane)
    resid = d_sr + (sol["sigma_r"] - sol["sigma_theta"]) / r
    assert np.max(np.abs(resid)) * A < 1e-7 * p


@pytest.mark.parametrize("plane", ["strain", "stress"])
def test_displacement_is_compatible_with_hookes_law(plane):
    """eps_r = du/dr (finite differences) and eps_theta = u/r equal Hooke's law of the stresses:
    plane strain eps = (1+nu)/E [(1-nu) sigma - nu sigma_other], sigma_z = nu (sigma_r +
    sigma_theta); plane stress eps = (sigma - nu sigma_other)/E, sigma_z = 0."""
    p = 3e6
    r = np.linspace(A, B, 7)
    sol = lame(r, A, B, p, E, NU, plane)
    eps_r = _central_difference("u", r, p, plane)
    eps_t = sol["u"] / r
    sr, st = sol["sigma_r"], sol["sigma_theta"]
    if plane == "strain":
        hooke_r = (1 + NU) / E * ((1 - NU) * sr - NU * st)
        hooke_t = (1 + NU) / E * ((1 - NU) * st - NU * sr)
        np.testing.assert_allclose(sol["sigma_z"], NU * (sr + st), rtol=1e-13)
    else:
        hooke_r, hooke_t = (sr - NU * st) / E, (st - NU * sr) / E
        assert np.all(sol["sigma_z"] == 0.0)
    np.testing.assert_allclose(eps_r, hooke_r, rtol=1e-8)
    np.testing.assert_allclose(eps_t, hooke_t, rtol=1e-13)


def test_compliance_is_u_a_per_pascal():
    for plane in ("strain", "stress"):
        c = ring_compliance(A, B, E, NU, plane)
        assert c == pytest.approx(lame(A, A, B, 10e6, E, NU, plane)["u"] / 10e6, rel=1e-14)


# --- the vessel's equilibrium against docs/validation.md §5 ---------------------------------------


@pytest.mark.parametrize(
    "plane,p0,p,ratio,u_a",
    [
        ("strain", 101325.0, "92600", "0.91389", "9.4955e-7"),
        ("strain", 10e6, "9.13553e6", "0.91355", "9.3679e-5"),
        ("stress", 101325.0, "92041", "0.90837", "1.0104e-6"),
        ("stress", 10e6, "9.08017e6", "0.90802", "9.9680e-5"),
    ],
)
def test_vessel_table(plane, p0, p, ratio, u_a):
    pf, ua = vessel_equilibrium(A, B, p0, K_WATER, E, NU, plane)
    assert_printed(pf, p)
    assert_printed(pf / p0, ratio)
    assert_printed(ua, u_a)


def _root_50_digits(p0: float, c: float) -> Decimal:
    """The root of p = K[(1 + p0/K)(a/(a + c p))^2 - 1] by bisection in 50-digit decimals,
    the equation as written (docs/validation.md §5)."""
    with localcontext() as ctx:
        ctx.prec = 50
        a, k, q0, cc = Decimal(A), Decimal(K_WATER), Decimal(p0), Decimal(c)
        lo, hi = min(Decimal(0), q0), max(Decimal(0), q0)
        for _ in range(170):
            mid = (lo + hi) / 2
            if k * ((1 + q0 / k) * (a / (a + cc * mid)) ** 2 - 1) - mid > 0:
                lo = mid
            else:
                hi = mid
        return (lo + hi) / 2


@pytest.mark.parametrize("plane", ["strain", "stress"])
@pytest.mark.parametrize("p0", [101325.0, 10e6, -2e6, 1e-3, 1e9])
def test_vessel_root_to_1e14(plane, p0):
    p, ua = vessel_equilibrium(A, B, p0, K_WATER, E, NU, plane)
    c = ring_compliance(A, B, E, NU, plane)
    ref = float(_root_50_digits(p0, c))
    assert abs(p - ref) <= 1e-14 * abs(ref)
    assert ua == pytest.approx(c * p, rel=1e-15)


def test_vessel_limits():
    assert vessel_equilibrium(A, B, 0.0, K_WATER, E, NU) == (0.0, 0.0)
    # a rigid ring keeps the volume, hence the pressure
    p, _ = vessel_equilibrium(A, B, 1e6, K_WATER, 1e30, NU)
    assert p == pytest.approx(1e6, rel=1e-12)


@pytest.mark.parametrize(
    "call",
    [
        lambda: lame(A, A, A, 1e6, E, NU, "strain"),  # b not > a
        lambda: lame(A, -A, B, 1e6, E, NU, "strain"),
        lambda: lame(A, A, B, 1e6, E, 0.5, "strain"),
        lambda: lame(A, A, B, 1e6, -E, NU, "strain"),
        lambda: lame(A, A, B, 1e6, E, NU, "3d"),
        lambda: lame(0.0, A, B, 1e6, E, NU, "strain"),
        lambda: lame(A, A, B, float("nan"), E, NU, "strain"),
        lambda: vessel_equilibrium(A, B, 1e5, 0.0, E, NU),
        lambda: vessel_equilibrium(A, B, -K_WATER, K_WATER, E, NU),
        lambda: paper_vessel(DX, 0, 5),
        lambda: paper_vessel(DX, 20, 2.5),
        lambda: paper_vessel(-DX),
    ],
)
def test_bad_input_is_refused(call):
    with pytest.raises(InputError):
        call()


# --- geometry: the lattice layout ------------------------------------------------------------


def _cells(points: np.ndarray, dx: float) -> set[tuple[int, int]]:
    """Lattice indices (i, j) of points at ((i + 1/2) dx, (j + 1/2) dx); checks they are."""
    k = points / dx - 0.5
    idx = np.round(k)
    assert np.max(np.abs(k - idx)) < 1e-9
    return {tuple(v) for v in idx.astype(int)}


@pytest.mark.parametrize("dx,n_inner,n_wall", [(DX, 20, 5), (0.01, 7, 3)])
def test_water_and_ring_tile_the_full_disk(dx, n_inner, n_wall):
    water, ring = paper_vessel(dx, n_inner, n_wall)
    assert water.radius == pytest.approx(n_inner * dx) and ring.inner == water.radius
    assert ring.outer == pytest.approx((n_inner + n_wall) * dx)
    w, r = fill(water, dx), fill(ring, dx)
    cw, cr = _cells(w, dx), _cells(r, dx)
    assert len(cw) == w.shape[0] and len(cr) == r.shape[0]
    assert not cw & cr
    assert cw | cr == _cells(fill(Disk((0.0, 0.0), ring.outer), dx), dx)
    pts = vessel_points("lattice", dx, n_inner, n_wall)
    assert np.array_equal(pts["water_x"], w) and np.array_equal(pts["ring_x"], r)
    assert np.all(pts["water_volume"] == dx * dx) and np.all(pts["ring_volume"] == dx * dx)


def test_inner_surface_particles_face_the_water():
    water, ring = paper_vessel()
    wet = _cells(fill(water, DX), DX)
    X = fill(ring, DX)
    mask = inner_surface(X, A, DX)
    ij = np.round(X / DX - 0.5).astype(int)
    expected = [bool({(i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1)} & wet) for i, j in ij]
    assert mask.tolist() == expected and 0 < mask.sum() < X.shape[0]


def test_lattice_radii_are_not_the_cause():
    """Lamé with the lattice's area-equivalent radii (a = dx sqrt(n_water/pi), b likewise with
    water + ring; the same load per radian, p a/a_eff) moves u at the inner particles and the
    mid-wall hoop stress by < 0.5 %: the lattice ring's 8-10 % miss is not its mean radii."""
    water, ring = paper_vessel()
    n_w, X = fill(water, DX).shape[0], fill(ring, DX)
    a_eff, b_eff = DX * math.sqrt(n_w / math.pi), DX * math.sqrt((n_w + X.shape[0]) / math.pi)
    r = np.hypot(X[:, 0], X[:, 1])
    inner, mid = inner_surface(X, A, DX), np.abs(r - 0.5 * (A + B)) <= 0.5 * DX
    for plane in ("strain", "stress"):
        nominal = lame(r, A, B, 1e6, E, NU, plane)
        eff = lame(r, a_eff, b_eff, 1e6 * A / a_eff, E, NU, plane)
        for key, sel in (("u", inner), ("sigma_theta", mid)):
            assert abs(eff[key][sel].mean() / nominal[key][sel].mean() - 1) < 0.005


# --- geometry: the polar (body-fitted) layout ------------------------------------------------


def _layers(x: np.ndarray, dx: float) -> np.ndarray:
    """Layer index k of points on the circles r = (k + 1/2) dx; checks they are."""
    k = np.hypot(x[:, 0], x[:, 1]) / dx - 0.5
    assert np.max(np.abs(k - np.round(k))) < 1e-12
    return np.round(k).astype(int)


@pytest.mark.parametrize("dx,n_inner,n_wall", [(DX, 20, 5), (0.01, 7, 3), (0.002, 1, 1)])
def test_polar_layers_and_exact_volumes(dx, n_inner, n_wall):
    """Layer k: n_k = max(1, round(2 pi r_k/dx)) particles at equal angles, turned by half a
    spacing on odd k; volumes sum to pi a² (water) and pi (b² − a²) (ring) to 1e-12."""
    pts = vessel_points("polar", dx, n_inner, n_wall)
    a, b = n_inner * dx, (n_inner + n_wall) * dx
    assert abs(pts["water_volume"].sum() / (math.pi * a * a) - 1) < 1e-12
    assert abs(pts["ring_volume"].sum() / (math.pi * (b * b - a * a)) - 1) < 1e-12
    kw, kr = _layers(pts["water_x"], dx), _layers(pts["ring_x"], dx)
    assert set(kw) == set(range(n_inner)) and set(kr) == set(range(n_inner, n_inner + n_wall))
    x = np.concatenate([pts["water_x"], pts["ring_x"]])
    vol = np.concatenate([pts["water_volume"], pts["ring_volume"]])
    for k in range(n_inner + n_wall):
        sel = np.concatenate([kw, kr]) == k
        r_k = (k + 0.5) * dx
        n_k = max(1, round(2 * math.pi * r_k / dx))
        assert sel.sum() == n_k
        np.testing.assert_allclose(vol[sel], math.pi * ((k + 1) ** 2 - k**2) * dx * dx / n_k)
        steps = np.arctan2(x[sel, 1], x[sel, 0]) / (2 * math.pi) * n_k - 0.5 * (k % 2)
        assert np.max(np.abs(steps - np.round(steps))) < 1e-9
    # the builders' window: every volume within a factor 2 of dx^2
    assert 0.5 < vol.min() / dx**2 and vol.max() / dx**2 < 2


def test_polar_water_and_ring_fit_without_close_pairs():
    """No two particles of water + ring closer than dx/2 (the closest: layer 0's 3 particles,
    sqrt(3)/2 dx apart); the water's outer layer (r = a − dx/2) and the ring's inner layer
    (r = a + dx/2) are dx apart radially, like any two neighbouring layers."""
    from scipy.spatial import cKDTree

    pts = vessel_points()
    x = np.concatenate([pts["water_x"], pts["ring_x"]])
    d, _ = cKDTree(x).query(x, 2)
    assert d[:, 1].min() > 0.5 * DX
    assert d[:, 1].min() == pytest.approx(math.sqrt(3) / 2 * DX, rel=1e-12)
    r_w, r_r = np.hypot(*pts["water_x"].T), np.hypot(*pts["ring_x"].T)
    assert r_w.max() == pytest.approx(A - DX / 2, rel=1e-13)
    assert r_r.min() == pytest.approx(A + DX / 2, rel=1e-13)
    assert r_r.min() - r_w.max() == pytest.approx(DX, rel=1e-12)


def test_ring_builder_makes_the_paper_ring():
    for plane in ("strain", "stress"):
        model = ring_builder(plane, layout="lattice").build()
        assert model.body_names == ["ring"] and model.plane == plane and model.dim == 2
        assert model.materials == [lf.STEEL]
        assert model.n == fill(paper_vessel()[1], DX).shape[0]
        assert model.region("inner").size == inner_surface(model.X, A, DX).sum()
    pts = vessel_points()
    model = ring_builder(thickness=0.5).build()  # polar, the default
    assert model.body_names == ["ring"] and np.array_equal(model.X, pts["ring_x"])
    np.testing.assert_allclose(model.volume, 0.5 * pts["ring_volume"], rtol=1e-15)
    r = np.hypot(model.X[:, 0], model.X[:, 1])
    for region, radius in (("inner", A + DX / 2), ("outer", B - DX / 2)):
        idx = model.region(region)
        assert np.allclose(r[idx], radius) and np.sum(np.isclose(r, radius)) == idx.size


@pytest.mark.parametrize(
    "call",
    [
        lambda: vessel_points("hexagonal"),
        lambda: vessel_points("polar", DX, 0, 5),
        lambda: vessel_points("polar", -DX),
        lambda: ring_builder(layout="square"),
        lambda: polar_layers(3, 3, DX),
        lambda: polar_layers(-1, 3, DX),
        lambda: polar_layers(0, 2.5, DX),
        lambda: vessel_ring(layout="staircase", refine=False, compare=False),
    ],
)
def test_bad_layout_input_is_refused(call):
    with pytest.raises(InputError):
        call()


# --- the arc-share pressure load -------------------------------------------------------------


def test_pressure_load_has_the_true_circles_resultants():
    """Any half or quadrant of the lattice ring carries p times its chord; the total force and
    moment vanish; the total magnitude is the inscribed polygon's perimeter (within
    (dtheta)^2/24 of 2 pi a)."""
    p = 3e6
    X = fill(paper_vessel()[1], DX)
    X = X[inner_surface(X, A, DX)]
    f = pressure_forces(X, A, p)
    scale = p * A
    assert np.max(np.abs(f.sum(axis=0))) < 1e-13 * scale * X.shape[0]
    assert abs(np.sum(X[:, 0] * f[:, 1] - X[:, 1] * f[:, 0])) < 1e-13 * scale * A * X.shape[0]
    upper = X[:, 1] > 0
    np.testing.assert_allclose(f[upper].sum(axis=0), [0.0, 2 * scale], atol=1e-12 * scale)
    quad = (X[:, 0] > 0) & (X[:, 1] > 0)
    np.testing.assert_allclose(f[quad].sum(axis=0), [scale, scale], rtol=1e-12)
    total = np.sum(np.linalg.norm(f, axis=1))
    dtheta = 2 * np.pi / X.shape[0]
    assert total <= 2 * np.pi * scale and total > 2 * np.pi * scale * (1 - 2 * dtheta**2 / 24)


def test_pressure_load_on_a_polar_layer_is_the_arc_resultant():
    """On the polar ring's first layer (n equal angles dtheta = 2 pi/n) each particle gets the
    resultant of p on the arc of r = a centred on it: 2 p a sin(dtheta/2), radial."""
    p = 3e6
    model = ring_builder().build()
    X = model.X[model.region("inner")]
    f = pressure_forces(X, A, p)
    n = X.shape[0]
    e_r = X / np.hypot(X[:, 0], X[:, 1])[:, None]
    np.testing.assert_allclose(
        f, 2 * p * A * math.sin(math.pi / n) * e_r, rtol=0, atol=1e-9 * p * A / n
    )


def test_ring_loaded_with_the_existing_pressure_condition_is_off():
    """Why the case builds its own load: lf.Pressure (p dx along the estimated normal of each
    surface particle) gives a quadrant resultant far from p times the chord on a staircase."""
    model = ring_builder(layout="lattice").build()
    idx = model.region("inner")
    n = model.normals[idx]
    X = model.X[idx]
    quad = (X[:, 0] > 0) & (X[:, 1] > 0)
    resultant = np.linalg.norm(DX * n[quad].sum(axis=0))  # per pascal
    assert abs(resultant / (A * math.sqrt(2)) - 1) > 0.05


# --- the particle ring under internal pressure (docs/validation.md §4) ----------------------------


@functools.cache
def _ring(plane):
    # the refined rings (dx/2) cost ~9 s: run them once, at plane strain
    return vessel_ring(plane, refine=plane == "strain")


@pytest.mark.parametrize("plane", ["strain", "stress"])
@pytest.mark.parametrize("quantity", ["u_a", "sigma_theta_mid"])
def test_polar_ring_meets_the_targets(plane, quantity):
    """Issue 5 (iii): u at the inner particles within 2 %, mid-wall hoop stress within 3 % of
    Lamé (measured -0.9 % / -1.4 % plane strain, -0.7 % / -0.9 % plane stress)."""
    res = _ring(plane)
    assert res.parameters["layout"] == "polar"
    q = res.quantities[quantity]
    assert q.tolerance == {"u_a": 0.02, "sigma_theta_mid": 0.03}[quantity]
    assert q.passed, f"{quantity}: {q.value} vs {q.reference} ({q.note})"


@pytest.mark.parametrize("plane", ["strain", "stress"])
def test_polar_ring_is_compared_at_its_layers_radii(plane):
    """u_a is compared with Lamé at r = a + dx/2 (the first layer's radius), sigma_theta_mid
    with Lamé at r = (a + b)/2 (the middle of 5 layers); u_a_vs_u(a) with u(a)."""
    qs = _ring(plane).quantities
    sol = lame(np.array([A + DX / 2, 0.5 * (A + B), A]), A, B, 10e6, E, NU, plane)
    assert qs["u_a"].reference == pytest.approx(sol["u"][0], rel=1e-12)
    assert qs["sigma_theta_mid"].reference == pytest.approx(sol["sigma_theta"][1], rel=1e-12)
    assert qs["u_a_vs_u(a)"].reference == pytest.approx(sol["u"][2], rel=1e-14)
    assert _ring(plane).parameters["mid_particles"] == round(2 * math.pi * 22.5)


@pytest.mark.parametrize("plane", ["strain", "stress"])
def test_ring_solve_is_static_and_free_of_rigid_motion(plane):
    r = _ring(plane)
    assert r.parameters["residual"] <= 1e-8
    assert r.quantities["rigid_motion"].value < 1e-10


@pytest.mark.parametrize("plane", ["strain", "stress"])
def test_lattice_ring_is_softer_than_the_polar_ring(plane):
    """The paper-literal lattice ring misses the targets (measured u_a +8.4 % / +8.5 %,
    sigma_theta_mid +10.2 % / +10.4 %, strain / stress) because its body, a staircase, is
    softer than the circle (:func:`test_lattice_miss_is_the_staircase_body`): reported, not
    judged. Here: it is over 5 % softer than the polar ring in both quantities."""
    qs = _ring(plane).quantities
    for name in ("u_a", "sigma_theta_mid"):
        lat, pol = qs[f"lattice.{name}"], qs[name]
        assert lat.tolerance is None and "staircase body" in lat.note
        assert lat.value / lat.reference > pol.value / pol.reference + 0.05


def test_ring_error_shrinks_with_refinement():
    qs = _ring("strain").quantities
    for name in ("u_a", "sigma_theta_mid"):
        assert qs[f"refined.{name}"].rel_error < qs[name].rel_error
        assert qs[f"lattice.refined.{name}"].rel_error < 0.5 * qs[f"lattice.{name}"].rel_error


# --- an independent continuum model of the staircase body ------------------------------------

SIDES = ((1, 0), (-1, 0), (0, 1), (0, -1))


def _staircase_fe(cells: np.ndarray, m: int, plane: str, traction) -> np.ndarray:
    """Bilinear-quad finite elements, m x m per lattice cell [i dx, (i+1) dx] x [j dx, (j+1) dx],
    of the union of ``cells`` (n, 2) int (2x2 Gauss, Hooke's law in plane strain/stress;
    Zienkiewicz & Taylor, *The Finite Element Method*, vol. 1, §8), loaded by
    ``traction(cell, side, x (2, 2)) -> (2, 2)`` [Pa] on the exposed faces (consistent nodal
    loads, 2-point Gauss per element edge), rigid modes removed by Lagrange multipliers.
    Returns u (n, 2) [m] at the cell centres (a node, m even)."""
    import scipy.sparse as sp
    import scipy.sparse.linalg as spl

    h = DX / m
    lam, G = E * NU / ((1 + NU) * (1 - 2 * NU)), E / (2 * (1 + NU))
    if plane == "stress":
        lam = 2 * lam * G / (lam + 2 * G)
    D = np.array([[lam + 2 * G, lam, 0], [lam, lam + 2 * G, 0], [0, 0, G]])
    Ke = np.zeros((8, 8))
    for xi in (-1, 1):
        for eta in (-1, 1):
            xg, eg = xi / math.sqrt(3), eta / math.sqrt(3)
            dxi = 0.5 * np.array([-(1 - eg), 1 - eg, 1 + eg, -(1 + eg)])  # h * d/dx
            deta = 0.5 * np.array([-(1 - xg), -(1 + xg), 1 + xg, 1 - xg])
            Bm = np.zeros((3, 8))
            Bm[0, 0::2], Bm[1, 1::2], Bm[2, 0::2], Bm[2, 1::2] = dxi, deta, deta, dxi
            Ke += Bm.T @ D @ Bm / 4  # B = Bm/h, Gauss weight h^2/4
    sub = np.stack(np.meshgrid(np.arange(m), np.arange(m), indexing="ij"), -1).reshape(-1, 2)
    low = (cells[:, None, :] * m + sub[None]).reshape(-1, 2)
    corners = np.stack([low + c for c in ((0, 0), (1, 0), (1, 1), (0, 1))], 1)
    keys, nid = np.unique(corners.reshape(-1, 2), axis=0, return_inverse=True)
    nd = 2 * keys.shape[0]
    dofs = np.stack([2 * nid, 2 * nid + 1], -1).reshape(-1, 8)
    rows, cols = np.repeat(dofs, 8, 1).ravel(), np.tile(dofs, (1, 8)).ravel()
    K = sp.csr_matrix((np.tile(Ke.ravel(), dofs.shape[0]), (rows, cols)), shape=(nd, nd))
    xy = keys * h
    R = np.zeros((nd, 3))
    R[0::2, 0], R[1::2, 1], R[0::2, 2], R[1::2, 2] = 1, 1, -xy[:, 1], xy[:, 0]
    node = {(int(i), int(j)): k for k, (i, j) in enumerate(keys)}
    f, cellset = np.zeros(nd), {tuple(c) for c in cells.tolist()}
    g = 0.5 + np.array([-0.5, 0.5]) / math.sqrt(3)  # Gauss points on [0, 1], weights 1/2
    for c in map(tuple, cells.tolist()):
        for s in SIDES:
            if (c[0] + s[0], c[1] + s[1]) in cellset:
                continue
            axis = 0 if s[0] else 1  # the face is the line I (axis 0) or J = const
            fixed = (c[axis] + (s[axis] > 0)) * m
            along = [
                (fixed, k) if axis == 0 else (k, fixed)
                for k in range(c[1 - axis] * m, (c[1 - axis] + 1) * m + 1)
            ]
            ids = [node[k] for k in along]
            for p, q in zip(ids[:-1], ids[1:], strict=True):
                t = traction(c, s, xy[p] + g[:, None] * (xy[q] - xy[p])) * (0.5 * h)
                f[2 * p : 2 * p + 2] += (1 - g) @ t
                f[2 * q : 2 * q + 2] += g @ t
    system = sp.bmat([[K, sp.csr_matrix(R)], [sp.csr_matrix(R.T), None]]).tocsc()
    u = spl.splu(system).solve(np.concatenate([f, np.zeros(3)]))[:nd].reshape(-1, 2)
    return u[[node[(i * m + m // 2, j * m + m // 2)] for i, j in cells.tolist()]]


@pytest.mark.parametrize("plane", ["strain", "stress"])
def test_lattice_miss_is_the_staircase_body(plane):
    """The body the lattice ring fills (the union of its cells) is itself much softer than
    Lamé's circle. A finite-element model of it (4 x 4 quads per cell, 0.3 s):
    (1) loaded on all its faces with Lamé's traction sigma n, it carries Lamé's field (u at
    every cell centre within 0.1 %): a check of the FE, and the staircase is not wrong per se;
    (2) loaded on its inner faces with the case's arc-share forces (each particle's force
    spread evenly over its inner faces), outer faces free, u at the inner particles is > 8 %
    above Lamé. Displacement FE converges from the stiff side: measured +8.3, +9.7, +10.4,
    +10.7 % at 2, 4, 8, 16 quads per cell side (plane strain). (3) The particle lattice ring
    is closer to this body than to Lamé; the polar ring is not."""
    X = fill(paper_vessel()[1], DX)
    cells = np.round(X / DX - 0.5).astype(int)
    r = np.hypot(X[:, 0], X[:, 1])
    e_r = X / r[:, None]
    inner = inner_surface(X, A, DX)
    ref = lame(r, A, B, 10e6, E, NU, plane)

    def lame_traction(c, s, x):
        rr = np.hypot(x[:, 0], x[:, 1])
        er = x / rr[:, None]
        et = np.stack([-er[:, 1], er[:, 0]], 1)
        sol, n = lame(rr, A, B, 10e6, E, NU, plane), np.asarray(s, float)
        return (sol["sigma_r"] * (er @ n))[:, None] * er + (sol["sigma_theta"] * (et @ n))[
            :, None
        ] * et

    u = np.sum(_staircase_fe(cells, 4, plane, lame_traction) * e_r, axis=1)
    assert np.max(np.abs(u / ref["u"] - 1)) < 1e-3

    force = dict(
        zip(map(tuple, cells[inner].tolist()), pressure_forces(X[inner], A, 10e6), strict=True)
    )
    cellset = {tuple(c) for c in cells.tolist()}

    mid = 0.5 * (A + B)

    def inner_faces(c):  # exposed faces on the water's side of the mid-wall circle
        exposed = [s for s in SIDES if (c[0] + s[0], c[1] + s[1]) not in cellset]
        return [
            s
            for s in exposed
            if math.hypot(c[0] + 0.5 + s[0] / 2, c[1] + 0.5 + s[1] / 2) * DX < mid
        ]

    def arc_traction(c, s, x):
        if c not in force or s not in inner_faces(c):
            return np.zeros_like(x)
        return np.tile(force[c] / (len(inner_faces(c)) * DX), (x.shape[0], 1))

    u = np.sum(_staircase_fe(cells, 4, plane, arc_traction) * e_r, axis=1)
    body = u[inner].mean() / ref["u"][inner].mean()
    assert body > 1.08
    qs = _ring(plane).quantities
    lattice = qs["lattice.u_a"].value / qs["lattice.u_a"].reference
    polar = qs["u_a"].value / qs["u_a"].reference
    assert abs(lattice / body - 1) < abs(lattice - 1)
    assert abs(polar / body - 1) > abs(polar - 1)
