"""The Lamé thick-walled ring and the paper's water-filled pressure vessel (docs/validation.md §4–5).

Analytical references (SI units; Timoshenko & Goodier, *Theory of Elasticity*, §28):
a ring a <= r <= b under internal pressure p, free outside, with A = p a²/(b² − a²) and
B = p a² b²/(b² − a²) [Pa]:

    sigma_r = A − B/r²,  sigma_theta = A + B/r²,
    plane strain: u = (1 + nu)/E [(1 − 2 nu) A r + B/r],  sigma_z = 2 nu A,
    plane stress: u = [(1 − nu) A r + (1 + nu) B/r]/E,       sigma_z = 0.

The water-filled vessel (§5): linear water p = K(rho/rho0 − 1) at initial gauge pressure p0
pushes the ring out by u(a) = c p (c the ring's compliance); mass conservation in the disk of
radius a + u(a) gives p = K[(1 + p0/K)(a/(a + c p))² − 1].

The paper's geometry: a water disk of radius a = 20 dx inside a steel ring from a to
b = 25 dx, dx = 0.0234 m, centred at the origin, in two particle layouts (:func:`vessel_points`):

- "polar" (the default, validated): particles on the circles r_k = (k + 1/2) dx, k = 0, 1, ...,
  n_k = max(1, round(2 pi r_k/dx)) at equal angles per layer, alternate layers turned by half
  a spacing (:func:`polar_layers`); each particle's volume is its share 2 pi r_k dx/n_k of the
  annulus k dx <= r <= (k + 1) dx, so the volumes fill r <= a and a <= r <= b exactly.
- "lattice" (paper-literal): both shapes cut from one square lattice, dx² per particle
  (:func:`paper_vessel`). The ring is then a staircase, +8.4 % too compliant against Lamé.
  That is the body, not the solid model: a finite-element model of the staircase body (the
  union of the ring's lattice cells, bilinear quadrilaterals 16 x 16 per cell, the same
  arc-share forces spread over each particle's exposed faces) is itself +10.7 % (plane strain)
  / +10.9 % (plane stress) more compliant than Lamé in u at the inner particles and +10.8 % in
  the mid-wall hoop stress (its corner "teeth" carry almost no hoop load); the particle ring is
  within 2.1 % of that body. The body-fitted polar ring with the same default solid model is
  within 1 % (u) and 1.4 % (mid-wall hoop stress) of Lamé.

Loading the inner surface: its particles are sorted by angle and each gets the angular share
[theta_(k-1/2), theta_(k+1/2)] between the midpoints to its neighbours. Its force is the
resultant of the uniform pressure on that arc of the *true* circle r = a,
f_k = p a t (sin theta_(k+1/2) − sin theta_(k-1/2), cos theta_(k-1/2) − cos theta_(k+1/2)),
so any sector made of whole shares carries exactly p times its chord, and the forces sum to zero
(the sum telescopes round the circle). On a polar layer (equal angles dtheta) the share is the
arc centred on the particle and f_k = 2 p a t sin(dtheta/2) e_r, exactly. The existing
:class:`~lagfsi.Pressure` condition (p dx along the estimated normal per surface particle)
gives a quadrant resultant 13 % low on the staircase (116 exposed particles carry 116 dx of
"area" where the circle has 2 pi a = 125.7 dx, and the estimated normals tilt off radial by up
to 28 degrees).
"""

from __future__ import annotations

import math
import time

import numpy as np

from ..core import Annulus, Disk, Region, fill
from ..errors import InputError, check_finite, check_positive
from ..solid import STEEL, ElasticSolid, Load, Model, ModelBuilder, Simulation, SolidOptions, stress
from .report import CaseResult

Array = np.ndarray
PAPER_DX = 0.0234  # m
PAPER_N_INNER = 20  # water radius in lattice spacings
PAPER_N_WALL = 5  # ring wall thickness in lattice spacings
PLANES = ("strain", "stress")


def _check_ring(a: float, b: float, E: float, nu: float, plane: str) -> tuple[float, float]:
    a = check_positive("ring.a", a)
    b = check_positive("ring.b", b)
    if not b > a:
        raise InputError("ring.b", b, f"an outer radius greater than the inner a = {a} m")
    check_positive("ring.E", E)
    nu_f = check_finite("ring.nu", nu)
    if not -1.0 < nu_f < 0.5:
        raise InputError("ring.nu", nu, "a number in (-1, 0.5)")
    if plane not in PLANES:
        raise InputError("ring.plane", plane, '"strain" or "stress"')
    return a, b


def lame(
    r: float | Array, a: float, b: float, p: float, E: float, nu: float, plane: str = "strain"
) -> dict[str, Array]:
    """Lamé solution of a ring (a <= r <= b [m]) under internal pressure p [Pa], free outside.

    ``r`` [m]: a radius or an array of radii (> 0; outside [a, b] the formulas are evaluated as
    they stand, for comparing particles whose centres lie just outside a nominal radius).
    ``plane``: "strain" (eps_z = 0) or "stress" (sigma_z = 0). E [Pa], nu [-].
    Returns arrays shaped like ``r``: ``sigma_r``, ``sigma_theta``, ``sigma_z`` [Pa] (0 in plane
    stress) and ``u`` [m], the radial displacement (module docstring; docs/validation.md §4).
    """
    a, b = _check_ring(a, b, E, nu, plane)
    p = check_finite("ring.p", p)
    r = np.asarray(r, float)
    if not (np.all(np.isfinite(r)) and np.all(r > 0)):
        raise InputError("ring.r", r, "radii > 0 m")
    A = p * a * a / (b * b - a * a)
    B = A * b * b
    if plane == "strain":
        u = (1.0 + nu) / E * ((1.0 - 2.0 * nu) * A * r + B / r)
        sz = np.full_like(r, 2.0 * nu * A)
    else:
        u = ((1.0 - nu) * A * r + (1.0 + nu) * B / r) / E
        sz = np.zeros_like(r)
    return {"sigma_r": A - B / r**2, "sigma_theta": A + B / r**2, "sigma_z": sz, "u": u}


def ring_compliance(a: float, b: float, E: float, nu: float, plane: str = "strain") -> float:
    """c = u(a)/p [m/Pa]: the inner wall's radial displacement per unit internal pressure."""
    return float(lame(a, a, b, 1.0, E, nu, plane)["u"])


def vessel_equilibrium(
    a: float, b: float, p0: float, K: float, E: float, nu: float, plane: str = "strain"
) -> tuple[float, float]:
    """Coupled equilibrium of a water-filled ring (docs/validation.md §5).

    Water of bulk modulus K [Pa] (p = K(rho/rho0 − 1)) at initial gauge pressure p0 [Pa] fills
    the ring a..b [m] (E [Pa], nu, ``plane``). Returns (p [Pa], u(a) = c p [m]) solving
    p = K[(1 + p0/K)(a/(a + c p))² − 1], c = :func:`ring_compliance`.

    Written as it stands, the bracket is 1 + O(1e-5) minus 1 at 1 atm, which loses 11 digits.
    Multiplying out with gamma = c/a [1/Pa] gives the cubic without that cancellation,
    g(p) = gamma² p³ + gamma (2 + K gamma) p² + (1 + 2 K gamma) p − p0 = 0,
    whose root lies between 0 and p0 (g(0) = −p0, g(p0) has the sign of p0); it is found by
    Newton's method kept inside that bracket, to a relative step of 1e-16.
    """
    K = check_positive("water.K", K)
    p0 = check_finite("water.p0", p0)
    if not p0 > -K:
        raise InputError("water.p0", p0, f"a gauge pressure > -K = {-K} Pa (a positive density)")
    c = ring_compliance(a, b, E, nu, plane)
    if p0 == 0.0:
        return 0.0, 0.0
    g2, g1, g0 = (c / a) ** 2, (c / a) * (2.0 + K * c / a), 1.0 + 2.0 * K * c / a

    def g(p: float) -> float:
        return ((g2 * p + g1) * p + g0) * p - p0

    lo, hi = min(0.0, p0), max(0.0, p0)
    if g(lo) > 0 or g(hi) < 0:
        raise InputError("water.p0", p0, "a pressure for which the ring has an equilibrium")
    p = p0 / g0  # the root when the ring's stiffening terms are dropped
    for _ in range(200):
        gp = g(p)
        if gp < 0:  # g increases through the root
            lo = max(lo, p)
        else:
            hi = min(hi, p)
        p_new = p - gp / ((3.0 * g2 * p + 2.0 * g1) * p + g0)
        if not lo <= p_new <= hi:
            p_new = 0.5 * (lo + hi)
        done = abs(p_new - p) <= 1e-16 * abs(p_new)
        p = p_new
        if done or gp == 0.0:
            break
    return float(p), float(c * p)


# ---------------------------------------------------------------------------------------------
# The paper's vessel as particles

LAYOUTS = ("polar", "lattice")


def _check_vessel(dx: float, n_inner: int, n_wall: int, layout: str = "lattice") -> float:
    dx = check_positive("vessel.dx", dx)
    for name, n in (("vessel.n_inner", n_inner), ("vessel.n_wall", n_wall)):
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise InputError(name, n, "an integer >= 1 (lattice spacings)")
    if layout not in LAYOUTS:
        raise InputError("vessel.layout", layout, '"polar" or "lattice"')
    return dx


def paper_vessel(
    dx: float = PAPER_DX, n_inner: int = PAPER_N_INNER, n_wall: int = PAPER_N_WALL
) -> tuple[Disk, Annulus]:
    """The water disk (radius a = n_inner dx) and the ring (a to b = (n_inner + n_wall) dx),
    centred at the origin [m].

    :func:`lagfsi.core.geometry.fill` anchors its lattice at the shape's lower bound, −a resp. −b,
    both whole multiples of dx, so both shapes get particles at ((i + 1/2) dx, (j + 1/2) dx):
    the same lattice. No centre lies on either circle (r²/dx² is an integer + 1/2), so the two
    fills do not overlap and together tile the disk of radius b.
    """
    dx = _check_vessel(dx, n_inner, n_wall)
    a, b = n_inner * dx, (n_inner + n_wall) * dx
    return Disk((0.0, 0.0), a), Annulus((0.0, 0.0), a, b)


def polar_layers(k0: int, k1: int, dx: float) -> tuple[Array, Array]:
    """Particles on the circles r_k = (k + 1/2) dx [m] about the origin, k = k0, ..., k1 − 1.

    Layer k has n_k = max(1, round(2 pi r_k/dx)) particles at theta_j = 2 pi (j + s_k)/n_k,
    s_k = 0 for even k and 1/2 for odd k. (The turn hardly matters: neighbouring layers' n_k
    differ by about 6, so their relative phase cycles round anyway; measured on the paper's
    ring, turns 0, 1/2 per alternate layer and golden-ratio steps give the same u and hoop
    stress to 4 digits. Both s_k keep every layer, hence the body, mirror-symmetric about the
    x axis.) Layers are dx apart radially and the chord 2 r_k sin(pi/n_k) is >= sqrt(3)/2 dx
    (layer 0: 3 particles), so no two particles are closer than 0.866 dx.
    Returns points (n, 2) [m] and volumes (n,) [m², per unit thickness]: each particle's equal
    share 2 pi r_k dx/n_k of its layer's annulus k dx <= r <= (k + 1) dx (area 2 pi r_k dx).
    """
    dx = check_positive("vessel.dx", dx)
    for name, k in (("layers.k0", k0), ("layers.k1", k1)):
        if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 0:
            raise InputError(name, k, "an integer >= 0 (a layer index)")
    if not k1 > k0:
        raise InputError("layers.k1", k1, f"a layer index above k0 = {k0}")
    xs, vols = [], []
    for k in range(k0, k1):
        r = (k + 0.5) * dx
        n = max(1, round(2.0 * math.pi * r / dx))
        theta = 2.0 * math.pi * (np.arange(n) + 0.5 * (k % 2)) / n
        xs.append(np.stack([r * np.cos(theta), r * np.sin(theta)], axis=1))
        vols.append(np.full(n, 2.0 * math.pi * r * dx / n))
    return np.concatenate(xs), np.concatenate(vols)


def vessel_points(
    layout: str = "polar",
    dx: float = PAPER_DX,
    n_inner: int = PAPER_N_INNER,
    n_wall: int = PAPER_N_WALL,
) -> dict[str, Array]:
    """The paper's vessel as particles (module docstring), centred at the origin.

    Returns ``water_x`` (n_w, 2) [m] and ``water_volume`` (n_w,) [m², per unit thickness] of
    the water disk r <= a = n_inner dx; ``ring_x`` (n_r, 2), ``ring_volume`` (n_r,) of the ring
    a..b = (n_inner + n_wall) dx. ``layout``: "polar" (:func:`polar_layers`; water layers 0 to
    n_inner − 1, ring layers n_inner to n_inner + n_wall − 1; the volumes sum to pi a² and
    pi (b² − a²)) or "lattice" (:func:`paper_vessel`'s shapes filled, dx² each).
    """
    dx = _check_vessel(dx, n_inner, n_wall, layout)
    if layout == "polar":
        wx, wv = polar_layers(0, n_inner, dx)
        rx, rv = polar_layers(n_inner, n_inner + n_wall, dx)
    else:
        water, ring = paper_vessel(dx, n_inner, n_wall)
        wx, rx = fill(water, dx), fill(ring, dx)
        wv, rv = np.full(wx.shape[0], dx * dx), np.full(rx.shape[0], dx * dx)
    return {"water_x": wx, "water_volume": wv, "ring_x": rx, "ring_volume": rv}


def inner_surface(X: Array, a: float, dx: float) -> Array:
    """(n,) bool: the particles (reference positions X (n, 2) [m] of the lattice ring) that face
    the water, i.e. have a face-neighbour lattice cell whose centre lies in the disk r <= a."""
    inside = np.zeros(X.shape[0], bool)
    for step in ((dx, 0.0), (-dx, 0.0), (0.0, dx), (0.0, -dx)):
        inside |= np.sum((X + np.asarray(step)) ** 2, axis=1) <= a * a
    return inside


def pressure_forces(X: Array, a: float, p: float, thickness: float = 1.0) -> Array:
    """Forces (n, 2) [N] on the inner-surface particles X (n, 2) [m] (centred at the origin)
    equivalent to a pressure p [Pa] on the circle r = a [m]: each particle gets the resultant
    over its angular share of the arc (module docstring), per ``thickness`` [m]."""
    theta = np.arctan2(X[:, 1], X[:, 0])
    order = np.argsort(theta)
    t = theta[order]
    nxt = np.append(t[1:], t[0] + 2.0 * np.pi)
    upper = 0.5 * (t + nxt)  # theta_(k+1/2)
    lower = np.roll(upper, 1)
    lower[0] -= 2.0 * np.pi  # theta_(-1/2), below theta_(0)
    f = np.empty_like(X)
    scale = p * a * thickness
    f[order, 0] = scale * (np.sin(upper) - np.sin(lower))
    f[order, 1] = scale * (np.cos(lower) - np.cos(upper))
    return f


def ring_builder(
    plane: str = "strain",
    dx: float = PAPER_DX,
    n_inner: int = PAPER_N_INNER,
    n_wall: int = PAPER_N_WALL,
    material: ElasticSolid = STEEL,
    thickness: float = 1.0,
    layout: str = "polar",
) -> ModelBuilder:
    """A 2-D ModelBuilder with the paper's steel ring as body "ring" (plane strain or stress)
    in the ``layout`` of :func:`vessel_points` and the named regions "inner" (the particles
    facing the water) and "outer". Polar: the first layer (r = a + dx/2) resp. the last
    (r = b − dx/2), each particle with its annulus share as volume. Lattice: the particles with
    a face-neighbour cell inside r <= a (:func:`inner_surface`) resp. outside r = b."""
    dx = _check_vessel(dx, n_inner, n_wall, layout)
    a, b = n_inner * dx, (n_inner + n_wall) * dx
    builder = ModelBuilder(2, dx, plane=plane, thickness=thickness)
    if layout == "polar":
        x, vol = polar_layers(n_inner, n_inner + n_wall, dx)
        builder.add_points("ring", x, material, volume=vol)

        def inner(X: Array) -> Array:  # the layers are dx apart
            return np.hypot(X[:, 0], X[:, 1]) < a + dx

        def outer(X: Array) -> Array:
            return np.hypot(X[:, 0], X[:, 1]) > b - dx

    else:
        builder.add_body("ring", paper_vessel(dx, n_inner, n_wall)[1], material)

        def inner(X: Array) -> Array:
            return inner_surface(X, a, dx)

        def outer(X: Array) -> Array:
            out = np.zeros(X.shape[0], bool)
            for step in ((dx, 0.0), (-dx, 0.0), (0.0, dx), (0.0, -dx)):
                out |= np.sum((X + np.asarray(step)) ** 2, axis=1) > b * b
            return out

    builder.add_region(Region("inner", inner, "ring"))
    builder.add_region(Region("outer", outer, "ring"))
    return builder


def add_inner_pressure(model: Model, a: float, p: float) -> Load:
    """Append the arc-share load of a pressure ``p`` [Pa] on the circle r = ``a`` [m]
    (:func:`pressure_forces`) on the model's "inner" region to ``model.loads``; returns it.

    Call it before making a Simulation of the model (the force evaluator sums the loads once).
    """
    idx = model.region("inner")
    force = pressure_forces(model.X[idx], a, check_finite("pressure", p), model.thickness)
    load = Load("inner_pressure", idx, force)
    model.loads.append(load)
    return load


# ---------------------------------------------------------------------------------------------
# The ring alone under a prescribed internal pressure (the solid half of the vessel)


def _polar(X: Array) -> tuple[Array, Array, Array]:
    r = np.hypot(X[:, 0], X[:, 1])
    e_r = X / r[:, None]
    e_t = np.stack([-e_r[:, 1], e_r[:, 0]], axis=1)
    return r, e_r, e_t


def ring_run(
    plane: str = "strain",
    pressure: float = 10e6,
    dx: float = PAPER_DX,
    n_inner: int = PAPER_N_INNER,
    n_wall: int = PAPER_N_WALL,
    material: ElasticSolid = STEEL,
    options: SolidOptions | None = None,
    tol: float = 1e-8,
    layout: str = "polar",
) -> dict:
    """Solve the ring (``layout``, :func:`ring_builder`) under internal ``pressure`` [Pa]
    statically; return measurements (SI).

    No kinematic condition: the arc-share load sums to zero force and zero moment and both
    layouts are mirror-symmetric, so dynamic relaxation never drives the rigid-body modes; their
    amplitude is returned (``rigid``, [m]) to show it. Returned arrays are per particle: ``r``
    [m], ``theta`` [rad], ``u_r`` [m], ``sigma_theta`` [Pa]; index arrays ``inner``,
    ``outer``, ``mid`` (|r − (a + b)/2| <= dx/2: for a polar wall of 5 layers the middle one,
    at r = (a + b)/2); the model and the solver's info.
    """
    p = check_finite("pressure", pressure)
    model = ring_builder(plane, dx, n_inner, n_wall, material, layout=layout).build(options)
    a, b = n_inner * dx, (n_inner + n_wall) * dx
    add_inner_pressure(model, a, p)
    sim = Simulation(model, log=None)
    info = sim.solve_static(tol=tol, solver="newton")
    X, u, m = model.X, sim.state.u, model.mass
    r, e_r, e_t = _polar(X)
    sig = stress(model, sim.state)[:, :2, :2]
    # rigid part: mass-weighted mean translation and best-fit rotation about the origin
    rot = float(np.sum(m * (X[:, 0] * u[:, 1] - X[:, 1] * u[:, 0])) / np.sum(m * r * r))
    rigid = max(float(np.linalg.norm(m @ u / m.sum())), abs(rot) * b)
    return {
        "model": model,
        "layout": layout,
        "a": a,
        "b": b,
        "r": r,
        "theta": np.arctan2(X[:, 1], X[:, 0]),
        "u_r": np.sum(u * e_r, axis=1),
        "sigma_theta": np.einsum("ni,nij,nj->n", e_t, sig, e_t),
        "inner": model.region("inner"),
        "outer": model.region("outer"),
        # the tolerance keeps both layers of an even polar wall (they lie dx/2 off the middle)
        "mid": np.flatnonzero(np.abs(r - 0.5 * (a + b)) <= 0.5 * dx * (1 + 1e-9)),
        "rigid": rigid,
        "info": info,
    }


#: Why the lattice ring misses Lamé (module docstring; a 4 x 4-quad version of that FE model is
#: tests/test_lame.py::test_lattice_miss_is_the_staircase_body).
STAIRCASE_NOTE = (
    "lattice (staircase) ring: a finite-element model of the staircase body (the union of its "
    "lattice cells, 16 x 16 bilinear quads per cell, the same arc-share load) is itself "
    "+10.7 % (strain) / +10.9 % (stress) more compliant than Lamé in u at these particles and "
    "+10.8 % in the mid-wall hoop stress (its corner teeth carry almost no hoop load): the "
    "geometry, not the solid model, is off. "
)


def _ring_rows(res: CaseResult, run: dict, plane: str, pressure: float, prefix: str) -> None:
    """Add ``run``'s comparisons with Lamé at the particles' radii, judged when no prefix."""
    mat, a, b = run["model"].materials[0], run["a"], run["b"]
    ref = lame(run["r"], a, b, pressure, mat.E, mat.nu, plane)
    u_r, s_t, ref_u, ref_s = run["u_r"], run["sigma_theta"], ref["u"], ref["sigma_theta"]
    inner, outer, mid, lattice = run["inner"], run["outer"], run["mid"], run["layout"] == "lattice"
    why = STAIRCASE_NOTE if lattice else ""
    first = "inner-surface particles (0.0-0.9 dx outside r = a)" if lattice else "first layer"
    rows = [
        ("u_a", u_r[inner], ref_u[inner], 0.02, f"{why}mean radial displacement of the {first}"),
        ("sigma_theta_mid", s_t[mid], ref_s[mid], 0.03,
         f"{why}mean hoop stress of the mid-wall particles (|r - (a + b)/2| <= dx/2)"),
        ("u_b", u_r[outer], ref_u[outer], None, "mean radial displacement, outer surface"),
        ("sigma_theta_a", s_t[inner], ref_s[inner], None, "mean hoop stress, inner surface"),
    ]  # fmt: skip
    if lattice:  # the staircase's anisotropy: its inner particles near the axes / diagonals
        theta = np.degrees(run["theta"][inner]) % 90.0
        for tag, sel in (
            ("axes", (theta < 10) | (theta > 80)),
            ("diagonals", abs(theta - 45) < 10),
        ):
            rows.append((f"u_a.{tag}", u_r[inner][sel], ref_u[inner][sel], None,
                         f"u_a of the inner particles within 10 degrees of the {tag}"))  # fmt: skip
    for name, value, reference, tol, note in rows:
        res.add(prefix + name, value.mean(), reference.mean(), None if prefix else tol,
                f"{note}, vs Lamé at their radii")  # fmt: skip


def vessel_ring(
    plane: str = "strain",
    pressure: float = 10e6,
    dx: float = PAPER_DX,
    n_inner: int = PAPER_N_INNER,
    n_wall: int = PAPER_N_WALL,
    material: ElasticSolid = STEEL,
    options: SolidOptions | None = None,
    tol: float = 1e-8,
    layout: str = "polar",
    refine: bool = True,
    compare: bool = True,
) -> CaseResult:
    """The paper's steel ring under a prescribed internal pressure, against Lamé (§4).

    Judged, on the ring in ``layout`` (issue 5 (iii)): ``u_a``, the mean radial displacement of
    the particles facing the water against the mean of Lamé u at *their own* radii, 2 % (a
    particle's displacement is that of the material point at its centre: for the polar ring the
    first layer, r = a + dx/2, where Lamé u is 1.1 % below u(a)); ``sigma_theta_mid``, the mean
    hoop stress of the mid-wall particles (polar: the layer k = n_inner + 2, r = (a + b)/2)
    against Lamé at their radii, 3 %. Lamé is evaluated with the nominal a, b.
    Informative: u(b), sigma_theta at the inner surface, u_a against u(a), the rigid-body
    motion, (``refine``) the same ring at dx/2, and (``compare``) the ring in the other layout
    (rows "lattice." or "polar."; a lattice ring also at dx/2 and with its error near the axes
    and near the diagonals; the notes of its rows give the staircase body's own compliance).
    """
    t0 = time.perf_counter()
    other = LAYOUTS[layout == "polar"]
    res = CaseResult(f"vessel_ring_{plane}")
    for prefix, lay in [("", layout)] + ([(f"{other}.", other)] if compare else []):
        run = ring_run(plane, pressure, dx, n_inner, n_wall, material, options, tol, lay)
        _ring_rows(res, run, plane, pressure, prefix)
        if prefix:
            res.parameters[f"{prefix}particles"] = run["model"].n
        else:
            a, b, inner, info = run["a"], run["b"], run["inner"], run["info"]
            res.parameters = {
                "plane": plane, "pressure_Pa": pressure, "dx": dx, "a": a, "b": b, "layout": lay,
                "particles": run["model"].n, "inner_particles": int(inner.size),
                "mid_particles": int(run["mid"].size), "solid": vars(run["model"].options),
                "material": {"E": material.E, "nu": material.nu, "rho": material.rho},
                "iterations": info.iterations, "residual": info.residual,
                "static_solver": info.solver,
                "load": "arc-share radial forces on the inner particles (lame.pressure_forces)",
            }  # fmt: skip
            u_a = float(lame(a, a, b, pressure, material.E, material.nu, plane)["u"])
            res.add("u_a_vs_u(a)", run["u_r"][inner].mean(), u_a, None,
                    "u_a against Lamé u at r = a (the particles lie outside)")  # fmt: skip
            res.add("rigid_motion", run["rigid"] / u_a, 0.0, None, "rigid-body translation / "
                    "rotation (times b) left by the unconstrained solve, over u(a)")  # fmt: skip
        if refine and (not prefix or lay == "lattice"):
            f = ring_run(plane, pressure, dx / 2, 2 * n_inner, 2 * n_wall, material, options,
                         tol, lay)  # fmt: skip
            ref = lame(f["r"], f["a"], f["b"], pressure, material.E, material.nu, plane)
            pairs = (("u_a", f["u_r"], "u", f["inner"]),
                     ("sigma_theta_mid", f["sigma_theta"], "sigma_theta", f["mid"]))  # fmt: skip
            for name, val, key, sel in pairs:
                res.add(f"{prefix}refined.{name}", val[sel].mean(), ref[key][sel].mean(), None,
                        f"{name}, the {lay} ring at dx/2 ({2 * n_wall} across)")  # fmt: skip
    res.wall_time_s = time.perf_counter() - t0
    return res


def vessel_ring_strain() -> CaseResult:
    """The ring at 10 MPa, plane strain (polar, with the lattice ring beside it)."""
    return vessel_ring("strain")


def vessel_ring_stress() -> CaseResult:
    """The ring at 10 MPa, plane stress (polar, with the lattice ring beside it)."""
    return vessel_ring("stress")
