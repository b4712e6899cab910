"""Rigid bodies against solid particles: signed distances, penalty contact and friction.

A solid particle i touches a rigid body when the signed distance phi of its centre to the
body's surface is below its half-size r_c = s_i / 2 (the cube's face reaches the surface):

    f_i = k_c (r_c - phi) n  +  f_t,     k_c = kappa_r (lambda + 2G) s^(dim-2) t,

n the body's outward normal at the nearest surface point. Compression only (no force for
phi >= r_c). Friction (Coulomb, optional): a tangential stick spring xi (Cundall & Strack
1979, Geotechnique 29:47), incremented by the particle's tangential displacement relative to
the body's material point since the last evaluation, f_t = -k_t xi, capped at mu |f_n| (slip).
The increment is computed from positions, not velocities, so that a repeated evaluation at
the same positions changes nothing. Shape codes: lagfsi.solid.rigid (BALL ... PARTICLES).

All kernels gather: particle i writes only row i. Units SI.
"""

from __future__ import annotations

import numba as nb
import numpy as np


@nb.njit(cache=True, inline="always")
def _ball(y, R, dim, n):
    r2 = 0.0
    for a in range(dim):
        r2 += y[a] * y[a]
    r = np.sqrt(r2)
    for a in range(dim):
        n[a] = y[a] / r if r > 0.0 else (1.0 if a == dim - 1 else 0.0)
    return r - R


@nb.njit(cache=True, inline="always")
def _box(y, h0, h1, h2, dim, n):
    """Signed distance to the box |y_a| <= h_a; outward normal into n."""
    out2 = 0.0
    qmax = -np.inf
    kmax = 0
    for a in range(dim):
        h = h0 if a == 0 else (h1 if a == 1 else h2)
        q = abs(y[a]) - h
        if q > 0.0:
            out2 += q * q
        if q > qmax:
            qmax = q
            kmax = a
    if out2 > 0.0:
        phi = np.sqrt(out2)
        for a in range(dim):
            h = h0 if a == 0 else (h1 if a == 1 else h2)
            q = abs(y[a]) - h
            sgn = 1.0 if y[a] >= 0.0 else -1.0
            n[a] = sgn * q / phi if q > 0.0 else 0.0
        return phi
    for a in range(dim):
        n[a] = 0.0
    n[kmax] = 1.0 if y[kmax] >= 0.0 else -1.0
    return qmax


@nb.njit(cache=True, inline="always")
def _cylinder(y, p, n):
    """Capped cylinder: radius p[0], unit axis p[1:4], half-length p[4] (inf: infinite)."""
    t = y[0] * p[1] + y[1] * p[2] + y[2] * p[3]
    e0 = y[0] - t * p[1]
    e1 = y[1] - t * p[2]
    e2 = y[2] - t * p[3]
    rp = np.sqrt(e0 * e0 + e1 * e1 + e2 * e2)
    if rp > 0.0:
        e0, e1, e2 = e0 / rp, e1 / rp, e2 / rp
    else:  # on the axis: any direction across it
        e0, e1, e2 = p[2], -p[1], 0.0
        if abs(p[3]) > 0.9:
            e0, e1, e2 = 1.0, 0.0, 0.0
    dr = rp - p[0]
    da = abs(t) - p[4]
    sgn = 1.0 if t >= 0.0 else -1.0
    if dr > 0.0 and da > 0.0:
        phi = np.sqrt(dr * dr + da * da)
        n[0] = (dr * e0 + da * sgn * p[1]) / phi
        n[1] = (dr * e1 + da * sgn * p[2]) / phi
        n[2] = (dr * e2 + da * sgn * p[3]) / phi
        return phi
    if dr >= da:
        n[0], n[1], n[2] = e0, e1, e2
        return dr
    n[0], n[1], n[2] = sgn * p[1], sgn * p[2], sgn * p[3]
    return da


@nb.njit(cache=True)
def signed_distance(kind, p, members, y, dim, n):
    """phi(y) [m] of body-frame point y (3,) and the outward unit normal into n (3,)."""
    if kind == 0:  # BALL
        return _ball(y, p[0], dim, n)
    if kind == 1:  # CYLINDER (3-D)
        return _cylinder(y, p, n)
    if kind == 2:  # HALF_SPACE
        phi = 0.0
        for a in range(dim):
            n[a] = p[a]
            phi += y[a] * p[a]
        return phi
    if kind == 3:  # BOX
        return _box(y, p[0], p[1], p[2], dim, n)
    # PARTICLES: union of member spheres (p[1] == 0) or cubes of half-size p[0]
    best = np.inf
    z = np.zeros(3)
    m = np.zeros(3)
    for k in range(members.shape[0]):
        for a in range(dim):
            z[a] = y[a] - members[k, a]
        if p[1] == 0.0:
            phi = _ball(z, p[0], dim, m)
        else:
            phi = _box(z, p[0], p[0], p[0], dim, m)
        if phi < best:
            best = phi
            for a in range(dim):
                n[a] = m[a]
    return best


@nb.njit(parallel=True, cache=True)
def rigid_contact_forces(
    x, r_c, k_n, kt_ratio, mu, kind, p, members, bound, c, Q, x_last, c_last, Q_last, slip, f, pt
):
    """Contact of one rigid body with the solid particles (see the comment above).

    x (N, dim) particle positions [m]; r_c (N,) half-sizes [m]; k_n (N,) normal penalty [N/m];
    kt_ratio k_t / k_n; mu Coulomb coefficient (0: frictionless, ``slip`` may be empty);
    kind, p, members, bound: the body's shape (lagfsi.solid.rigid); c (dim,), Q (dim, dim) its pose,
    c_last, Q_last and x_last (N, dim) those of the last evaluation (friction); slip (N, dim)
    the stick springs [m], updated. Writes the force on each particle into f (N, dim) [N] and
    the contact point into pt (N, dim) [m]; returns the number of particles in contact.
    """
    n, dim = x.shape
    touching = np.zeros(n, np.int64)
    for i in nb.prange(n):
        for a in range(dim):
            f[i, a] = 0.0
            pt[i, a] = x[i, a]
        # bounding sphere first, without allocating: most particles stop here
        r2 = 0.0
        for a in range(dim):
            r2 += (x[i, a] - c[a]) ** 2
        phi = np.inf
        if np.sqrt(r2) - bound < r_c[i]:
            y = np.zeros(3)
            nb_ = np.zeros(3)
            for a in range(dim):
                s = 0.0
                for b in range(dim):
                    s += Q[b, a] * (x[i, b] - c[b])  # y = Q^T (x - c)
                y[a] = s
            phi = signed_distance(kind, p, members, y, dim, nb_)
        if phi >= r_c[i]:
            if mu > 0.0:
                for a in range(dim):
                    slip[i, a] = 0.0
            continue
        touching[i] = 1
        nw = np.zeros(3)
        for a in range(dim):
            s = 0.0
            for b in range(dim):
                s += Q[a, b] * nb_[b]
            nw[a] = s
        fn = k_n[i] * (r_c[i] - phi)
        for a in range(dim):
            f[i, a] = fn * nw[a]
            pt[i, a] = x[i, a] - phi * nw[a]
        if mu > 0.0:
            # the body's material point that was at x_last last time, now at c + Q Q_last^T (.)
            yl = np.zeros(3)
            for a in range(dim):
                s = 0.0
                for b in range(dim):
                    s += Q_last[b, a] * (x_last[i, b] - c_last[b])
                yl[a] = s
            d = np.zeros(3)
            dn = 0.0
            old2 = 0.0
            sn = 0.0
            for a in range(dim):
                s = 0.0
                for b in range(dim):
                    s += Q[a, b] * yl[b]
                d[a] = x[i, a] - (c[a] + s)
                dn += d[a] * nw[a]
                old2 += slip[i, a] * slip[i, a]
                sn += slip[i, a] * nw[a]
            # turn the old spring into the current tangent plane, keeping its length
            new2 = 0.0
            for a in range(dim):
                slip[i, a] -= sn * nw[a]
                new2 += slip[i, a] * slip[i, a]
            scale = np.sqrt(old2 / new2) if new2 > 0.0 else 0.0
            mag2 = 0.0
            for a in range(dim):
                slip[i, a] = scale * slip[i, a] + (d[a] - dn * nw[a])
                mag2 += slip[i, a] * slip[i, a]
            kt = kt_ratio * k_n[i]
            cap = mu * fn
            if kt * np.sqrt(mag2) > cap:  # sliding: the spring stretches no further
                shrink = cap / (kt * np.sqrt(mag2))
                for a in range(dim):
                    slip[i, a] *= shrink
            for a in range(dim):
                f[i, a] -= kt * slip[i, a]
    return touching.sum()


@nb.njit(cache=True)
def rigid_reaction_sums(f, pt, c, f_total, force, torque):
    """Add the body's forces f (N, dim) [N] into f_total and sum the reaction on the body,
    force = -sum f_i (dim,) and torque = -sum (pt_i - c) x f_i (3,) [N m], serially in index
    order (the same answer whatever the thread count)."""
    n, dim = f.shape
    for a in range(dim):
        force[a] = 0.0
    for a in range(3):
        torque[a] = 0.0
    for i in range(n):
        if f[i, 0] == 0.0 and f[i, dim - 1] == 0.0 and (dim == 2 or f[i, 1] == 0.0):
            continue
        for a in range(dim):
            f_total[i, a] += f[i, a]
            force[a] -= f[i, a]
        rx = pt[i, 0] - c[0]
        ry = pt[i, 1] - c[1]
        if dim == 2:
            torque[2] -= rx * f[i, 1] - ry * f[i, 0]
        else:
            rz = pt[i, 2] - c[2]
            torque[0] -= ry * f[i, 2] - rz * f[i, 1]
            torque[1] -= rz * f[i, 0] - rx * f[i, 2]
            torque[2] -= rx * f[i, 1] - ry * f[i, 0]
