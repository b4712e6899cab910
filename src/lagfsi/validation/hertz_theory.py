"""Hertz's contact formulas (docs/validation.md §3; Johnson, *Contact Mechanics*, 1985, ch. 4-5)
and the seed paper's own recipe (§4.3, eqs. 16-19). SI units; E* = E/(1 - nu^2) against a
rigid indenter; 2-D loads P per unit length [N/m]."""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import quad
from scipy.optimize import brentq

from ..solid import STEEL, ElasticSolid

R_PAPER = 2.0  # m, the paper's disk
#: The paper's own figures (§4.3 text): load "2.66 to 5.98 kN", peak stress "7.3 to 10 GPa",
#: at the end points of its indentation range (its Fig. 3 is not digitised here).
PAPER_FIGURES = {26e-6: (2.66e3, 7.3e9), 49e-6: (5.98e3, 10.0e9)}


def e_star(material: ElasticSolid = STEEL) -> float:
    """E* = E / (1 - nu^2) [Pa] against a rigid indenter."""
    return material.E / (1 - material.nu**2)


def hertz_2d(P: float, R: float, Es: float) -> tuple[float, float]:
    """2-D (line load P [N/m]): half-width a = sqrt(4PR/(pi E*)) [m], p0 = 2P/(pi a) [Pa]."""
    a = math.sqrt(4 * P * R / (math.pi * Es))
    return a, 2 * P / (math.pi * a)


def indentation_2d(P: float, R: float, material: ElasticSolid, h: float) -> float:
    """d = (2P/(pi E*)) [ln(2h/a) - nu/(2(1 - nu))] [m], referenced at depth h [m]."""
    Es, nu = e_star(material), material.nu
    a, _ = hertz_2d(P, R, Es)
    return 2 * P / (math.pi * Es) * (math.log(2 * h / a) - nu / (2 * (1 - nu)))


def load_2d(d: float, R: float, material: ElasticSolid, h: float) -> float:
    """The line load P [N/m] for indentation d [m] at reference depth h (inverts the above)."""
    # d(P) rises monotonically while a < 0.98 h; bracket up to the load with a = h/2
    P_hi = math.pi * e_star(material) * (0.5 * h) ** 2 / (4 * R)
    if d >= indentation_2d(P_hi, R, material, h):
        raise ValueError(f"indentation {d} m is too deep for the log formula at h = {h} m")
    return math.exp(
        brentq(lambda q: indentation_2d(math.exp(q), R, material, h) - d, -30.0, math.log(P_hi))
    )


def half_plane_displacement(
    x: np.ndarray, depth: np.ndarray, P: float, R: float, material: ElasticSolid, n: int = 64
) -> np.ndarray:
    """Displacement (M, 2) [m] of an elastic half-plane (plane strain) under the Hertz pressure
    of a rigid cylinder, p(s) = p0 sqrt(1 - s^2/a^2), at points ``x`` [m] along the surface from
    the axis and ``depth`` [m] below it (arrays of shape (M,)). Components: along the surface
    and *up* (the model's y), so an indented surface has u_y < 0.

    Superposes Flamant's line load F (plane strain; from the stress function -(F/pi) r theta
    sin theta, theta measured from the load direction; cf. Johnson, *Contact Mechanics*, 1985,
    eqs. 2.19-2.20): with C = 2F/pi and alpha = (1 - 2 nu) C / (4G),
    u_r = -(1 - nu) C cos(theta) ln(r) / (2G) + alpha (cos(theta) - theta sin(theta)),
    u_theta = nu C sin(theta) / (2G) + (1 - nu) C sin(theta) ln(r) / (2G) - alpha theta cos(theta),
    over s = a sin(phi) with an n-point Gauss-Legendre rule in phi. The field is defined up to
    a rigid translation (the length unit inside ln r): use differences of it. Accurate to
    round-off a few a from the contact; near the surface under the contact the log singularity
    needs a much larger n.
    """
    E, nu = material.E, material.nu
    G = E / (2 * (1 + nu))
    a, p0 = hertz_2d(P, R, e_star(material))
    nodes, weights = np.polynomial.legendre.leggauss(n)
    phi, w = 0.5 * math.pi * nodes, 0.5 * math.pi * weights
    s = a * np.sin(phi)
    F = p0 * a * np.cos(phi) ** 2 * w  # p ds = p0 cos(phi) a cos(phi) dphi [N/m]
    xi = np.asarray(x, float)[:, None] - s[None, :]
    z = np.broadcast_to(np.asarray(depth, float)[:, None], xi.shape)
    r, th = np.hypot(xi, z), np.arctan2(xi, z)
    C = 2 * F / math.pi
    alpha = (1 - 2 * nu) * C / (4 * G)
    ln_r = np.log(r)
    u_r = -(1 - nu) * C * np.cos(th) * ln_r / (2 * G) + alpha * (np.cos(th) - th * np.sin(th))
    u_t = nu * C * np.sin(th) / (2 * G) + (1 - nu) * C * np.sin(th) * ln_r / (2 * G)
    u_t -= alpha * th * np.cos(th)
    # e_r = (sin th, cos th), e_theta = (cos th, -sin th) in (along, down) axes
    u_along = np.sum(u_r * np.sin(th) + u_t * np.cos(th), axis=1)
    u_down = np.sum(u_r * np.cos(th) - u_t * np.sin(th), axis=1)
    return np.stack([u_along, -u_down], axis=1)


def paper_recipe(d: float, R: float, Es: float) -> tuple[float, float]:
    """The paper's eqs. 18-19: a = R sin(acos((R - d)/R)) [m] (the chord of the undeformed
    overlap) and p_max = a E'/(2 R') [Pa]."""
    a = R * math.sin(math.acos((R - d) / R))
    return a, a * Es / (2 * R)


def hertz_3d(F: float, R: float, Es: float) -> tuple[float, float, float]:
    """3-D sphere: a = (3FR/(4E*))^(1/3) [m], d = a^2/R [m], p0 = 3F/(2 pi a^2) [Pa]."""
    a = (3 * F * R / (4 * Es)) ** (1 / 3)
    return a, a * a / R, 3 * F / (2 * math.pi * a * a)


def boussinesq_axis(F: float, R: float, material: ElasticSolid, z: float) -> float:
    """Half-space displacement [m] on the axis at depth z [m] under the Hertz pressure of load
    F [N]: the Boussinesq point solution u_z = F(1+nu)/(2 pi E) [2(1-nu)/rho + z^2/rho^3]
    (Johnson, Contact Mechanics, eq. 3.22) integrated over p = p0 sqrt(1 - r^2/a^2)."""
    E, nu = material.E, material.nu
    a, _, p0 = hertz_3d(F, R, e_star(material))

    def ring(theta: float) -> float:  # r = a sin(theta): p r dr = p0 a^2 cos^2 sin d(theta)
        r = a * math.sin(theta)
        rho = math.hypot(r, z)
        g = 2 * (1 - nu) / rho + z * z / rho**3
        return p0 * a * a * math.cos(theta) ** 2 * math.sin(theta) * 2 * math.pi * g

    val, _ = quad(ring, 0.0, 0.5 * math.pi, limit=200)
    return (1 + nu) / (2 * math.pi * E) * val


def force_3d_fixed_base(d: float, R: float, material: ElasticSolid, h: float) -> float:
    """Hertz load F [N] for which the sphere's approach to the axis point at depth h [m] is d:
    a^2/R - u_z(0, h) = d."""
    Es = e_star(material)
    F_far = 4 / 3 * Es * math.sqrt(R) * d**1.5
    return brentq(
        lambda F: hertz_3d(F, R, Es)[1] - boussinesq_axis(F, R, material, h) - d,
        0.5 * F_far,
        4.0 * F_far,
    )
