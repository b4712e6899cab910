"""Rigid bodies and contact: shapes' signed distances, the penalty force, the stable step,
prescribed and free motion, friction, particle-made bodies, and contact between deformable
bodies (several bodies, and one body folding onto itself)."""

import math

import numpy as np
import pytest

import lagfsi as lf
from lagfsi.solid import rigid as rb
from lagfsi.solid.forces import ForceEvaluator
from lagfsi.solid.integrate import MAX_COURANT
from lagfsi.solid.rigid_contact import signed_distance
from tests.helpers import STEELISH

RNG = np.random.default_rng(1)


def _phi(shape, dim, y):
    kind, p, members, x0, _ = shape.pack(dim)
    n = np.zeros(3)
    yy = np.zeros(3)
    yy[:dim] = np.asarray(y, float) - x0
    return signed_distance(kind, p, members, yy, dim, n), n[:dim]


# -- shapes -------------------------------------------------------------------------------------
@pytest.mark.parametrize("dim", [2, 3])
def test_ball_box_half_space_distances(dim):
    c = RNG.standard_normal(dim)
    ball = rb.RigidDisk(c, 0.7) if dim == 2 else rb.RigidSphere(c, 0.7)
    lo, hi = -np.ones(dim), np.array([2.0, 1.0, 0.5][:dim])
    box = rb.RigidBox(lo, hi)
    nrm = RNG.standard_normal(dim)
    half = rb.HalfSpace(c, nrm)
    for _ in range(50):
        y = 3 * RNG.standard_normal(dim)
        phi, n = _phi(ball, dim, y)
        r = np.linalg.norm(y - c)
        assert phi == pytest.approx(r - 0.7) and n == pytest.approx((y - c) / r)
        phi, n = _phi(half, dim, y)
        assert phi == pytest.approx((y - c) @ nrm / np.linalg.norm(nrm))
        # box: the distance outside, minus the distance to the nearest face inside
        q = np.maximum(lo - y, y - hi)
        outside = np.linalg.norm(np.maximum(q, 0))
        phi, n = _phi(box, dim, y)
        assert phi == pytest.approx(outside if outside > 0 else q.max())
        assert np.linalg.norm(n) == pytest.approx(1.0)
        if outside > 0:  # the normal points from the nearest box point to y
            nearest = np.clip(y, lo, hi)
            assert n == pytest.approx((y - nearest) / outside)


def test_cylinder_infinite_and_capped():
    axis = np.array([0.0, 1.0, 1.0]) / math.sqrt(2)
    inf = rb.RigidCylinder((0, 0, 0), 0.5, axis)
    cap = rb.RigidCylinder((0, 0, 0), 0.5, axis, length=2.0)
    for _ in range(50):
        y = 2 * RNG.standard_normal(3)
        t = y @ axis
        radial = np.linalg.norm(y - t * axis)
        phi, n = _phi(inf, 3, y)
        assert phi == pytest.approx(radial - 0.5)
        dr, da = radial - 0.5, abs(t) - 1.0
        want = math.hypot(dr, da) if (dr > 0 and da > 0) else max(dr, da)
        phi, n = _phi(cap, 3, y)
        assert phi == pytest.approx(want) and np.linalg.norm(n) == pytest.approx(1.0)


@pytest.mark.parametrize("style", ["sphere", "cube"])
def test_particle_body_is_the_union_of_its_members(style):
    pts = RNG.uniform(-1, 1, (7, 2))
    body = rb.ParticleRigid(pts, 0.3, style)
    for _ in range(40):
        y = 2 * RNG.standard_normal(2)
        if style == "sphere":
            want = np.min(np.linalg.norm(y - pts, axis=1) - 0.15)
        else:
            q = np.abs(y - pts) - 0.15
            want = np.min(
                np.where(q.max(axis=1) > 0, np.linalg.norm(np.maximum(q, 0), axis=1), q.max(axis=1))
            )
        assert _phi(body, 2, y)[0] == pytest.approx(want)
    one = rb.ParticleRigid(np.array([[0.3, -0.2]]), 0.4)
    disk = rb.RigidDisk((0.3, -0.2), 0.2)
    y = np.array([1.0, 2.0])
    assert _phi(one, 2, y)[0] == pytest.approx(_phi(disk, 2, y)[0])


def test_the_papers_disk_of_25_particles():
    body = lf.solid.semicircle_of_particles((0.0, 4.5), 2.0, 25, 0.25)
    assert body.points.shape == (25, 2)
    lowest = body.points[np.argmin(body.points[:, 1])]
    assert lowest == pytest.approx([0.0, 4.5 - 2.0 + 0.125])  # outer face on R
    gaps = np.linalg.norm(np.diff(body.points, axis=0), axis=1)
    # one particle thick and closed: neighbours 2 (R - dx/2) sin(pi/48) = 0.981 dx apart
    assert gaps == pytest.approx(np.full(24, 2 * 1.875 * math.sin(math.pi / 48)))
    assert np.all(gaps < 0.25) and np.all(gaps > 0.95 * 0.25)


# -- the contact force --------------------------------------------------------------------------
def _block_on_half_space(dim=2, n=4, dx=0.01, kappa=10.0, friction=0.0, gap=0.0, **kw):
    b = lf.ModelBuilder(dim, dx)
    b.add_box("block", (n,) * dim, STEELISH)
    normal = np.zeros(dim)
    normal[1] = 1.0
    b.add_rigid(
        "floor",
        rb.HalfSpace(np.zeros(dim) - gap * normal, normal),
        rb.Prescribed(),
        rb.RigidContact(kappa, friction),
    )
    for c in kw.get("conditions", []):
        b.add(c)
    return b.build()


@pytest.mark.parametrize("dim", [2, 3])
def test_penalty_force_compression_only_and_reaction(dim):
    m = _block_on_half_space(dim)
    sim = lf.Simulation(m, log=None)
    fe, s = sim.forces, sim.state
    k_cube = STEELISH.lam + 2 * STEELISH.G  # (lambda + 2G) dx^(dim-2) t, per particle
    k_cube *= m.dx ** (dim - 2)
    bottom = m.X[:, 1] < m.dx
    for shift in np.linspace(-0.2, 0.3, 11) * m.dx:
        s.u[:] = 0.0
        s.u[:, 1] = shift
        fe(s)
        pen = max(0.0, -shift)  # cube faces start exactly on the plane
        assert s.f_rigid[bottom, 1] == pytest.approx(np.full(bottom.sum(), 10 * k_cube * pen))
        assert np.all(s.f_rigid[~bottom] == 0) and np.all(s.f_rigid[:, 1] >= 0)
        assert lf.rigid_reaction(m, s, "floor") == pytest.approx(-s.f_rigid.sum(axis=0))


def test_particle_starting_inside_a_rigid_body_is_refused():
    with pytest.raises(lf.InputError, match="starts inside"):
        _block_on_half_space(gap=-0.6 * 0.01)


def test_bad_rigid_input_is_refused():
    b = lf.ModelBuilder(2, 0.01)
    b.add_box("block", (3, 3), STEELISH)
    with pytest.raises(lf.InputError, match="shape"):
        b.add_rigid("s", rb.RigidSphere((0, 0, 0), 1.0))
    with pytest.raises(lf.InputError, match="Prescribed for a half-space"):
        b.add_rigid("h", rb.HalfSpace((0, 0), (0, 1)), rb.Free(1.0, 1.0))
    with pytest.raises(lf.InputError, match="friction"):
        rb.RigidContact(friction=-0.1)
    with pytest.raises(lf.InputError, match="not used"):
        b.add_rigid("block", rb.RigidDisk((0, 1), 0.1))
    with pytest.raises(lf.InputError, match="not both"):
        b.add_rigid("p", rb.RigidDisk((0, 1), 0.1), rb.Prescribed((0, 1), (0, 1)))
    b.add_rigid("free", rb.RigidDisk((0.015, 0.5), 0.1), rb.Free(1.0, 1.0))
    sim = lf.Simulation(b.build(), log=None)
    with pytest.raises(lf.InputError, match="dynamic run"):
        sim.solve_static()
    with pytest.raises(lf.InputError, match="rigid body name"):
        lf.Simulation(_block_on_half_space(), log=None).solve_static(
            rigid_displacement={"nope": (0, 0)}
        )


# -- the stable step ----------------------------------------------------------------------------
def test_stable_step_includes_the_contact_stiffness_and_is_below_the_critical_one():
    dx, kappa = 0.01, 10.0
    m = _block_on_half_space(2, n=6, kappa=kappa, gap=0.0)
    c_p = STEELISH.p_wave_speed("strain")
    sim = lf.Simulation(m, log=None)
    w2 = kappa * (STEELISH.lam + 2 * STEELISH.G) / (STEELISH.rho * dx * dx)
    assert sim.dt == pytest.approx(0.3 * 2 / math.sqrt((2 * c_p / dx) ** 2 + w2))
    # omega_max^2 of M^-1 K with every bottom particle pressed into the floor (power iteration)
    fe = ForceEvaluator(m)
    s = sim.state
    base = np.zeros_like(m.X)
    base[:, 1] = -1e-4 * dx
    v = RNG.standard_normal(m.X.shape)
    s.u[:] = base
    fe(s)
    a0 = s.a.copy()
    lam = 0.0
    for _ in range(300):
        v /= np.linalg.norm(v)
        s.u[:] = base + 1e-9 * v
        fe(s)
        w = -(s.a - a0) / 1e-9
        lam = float(np.sum(w * v))
        v = w
    assert lam > (2 * c_p / dx) ** 2  # the contact does raise the top frequency
    assert 2 / math.sqrt(lam) > lf.solid.stable_time_step(m, MAX_COURANT)


# -- statics: penetration bounded, reaction equals the load -------------------------------------
@pytest.mark.parametrize("kappa", [1.0, 10.0])
def test_pressed_block_penetration_is_the_documented_fraction_of_dx(kappa):
    dx, sigma, n = 0.01, 2e8, 4
    top = lf.face_region("top", 1, "max", 1, dx)
    m = _block_on_half_space(2, n=n, kappa=kappa, conditions=[lf.Traction(top, (0.0, -sigma))])
    sim = lf.Simulation(m, log=None)
    info = sim.solve_static(tol=1e-9)
    assert info.converged
    s = sim.state
    bottom = m.X[:, 1] < dx
    pen = -s.u[bottom, 1]  # the bottom cube faces start on the floor
    want = sigma / (kappa * (STEELISH.lam + 2 * STEELISH.G)) * dx  # (p / M) dx / kappa
    # the forces sum to the load exactly; their spread over the row is the block's own
    assert pen.mean() == pytest.approx(want, rel=1e-6)
    assert pen.max() < 1.5 * want and pen.min() > 0.5 * want
    assert lf.rigid_reaction(m, s, "floor") == pytest.approx([0.0, -sigma * n * dx], rel=1e-7)
    assert lf.contact_pressure(m, s)[bottom].mean() == pytest.approx(sigma, rel=1e-7)


def test_static_hold_at_a_given_displacement_and_continuation():
    dx = 0.01
    b = lf.ModelBuilder(2, dx)
    b.add_box("block", (6, 4), STEELISH)
    b.add(lf.fixed(lf.face_region("base", 1, "min", 1, dx), 2))
    b.add_rigid("punch", rb.RigidBox((0.0, 4 * dx), (6 * dx, 5 * dx)), rb.Prescribed((0, -1e-7)))
    sim = lf.Simulation(b.build(), log=None)
    sim.solve_static(tol=1e-9)
    f1 = lf.rigid_reaction(sim.model, sim.state, "punch")[1]
    assert sim.state.rb_x[0, 1] == pytest.approx(4.5 * dx - 1e-7)
    sim.solve_static(tol=1e-9, rigid_displacement={"punch": (0.0, -2e-7)})
    f2 = lf.rigid_reaction(sim.model, sim.state, "punch")[1]
    assert f1 > 0 and f2 == pytest.approx(2 * f1, rel=1e-4)  # (near-)linear elasticity


# -- motion -------------------------------------------------------------------------------------
def test_prescribed_displacement_ramp_and_velocity():
    dx = 0.01
    b = lf.ModelBuilder(2, dx)
    b.add_box("block", (3, 3), STEELISH)
    b.add_rigid(
        "ramped", rb.RigidDisk((0.0, 1.0), 0.1), rb.Prescribed((0.0, -1e-3), ramp_time=1e-5)
    )
    b.add_rigid("moving", rb.RigidDisk((1.0, 1.0), 0.1), rb.Prescribed(velocity=(2.0, 0.0)))
    sim = lf.Simulation(b.build(), log=None)
    sim.run(t_end=6e-6)
    t = sim.state.t
    r = lf.solid.conditions.ramp(t, 1e-5)
    assert sim.state.rb_x[0] == pytest.approx([0.0, 1.0 - 1e-3 * r], rel=1e-12)
    assert sim.state.rb_x[1] == pytest.approx([1.0 + 2.0 * t, 1.0], rel=1e-12)
    assert np.all(sim.state.f_rigid == 0)


def test_free_body_under_gravity_and_spinning():
    dx = 0.01
    b = lf.ModelBuilder(2, dx)
    b.add_box("block", (3, 3), STEELISH)
    free = rb.Free.uniform_disk(0.05, 7800.0, gravity=(0.0, -9.81), velocity=(1.0, 2.0),
                                angular_velocity=3.0)  # fmt: skip
    b.add_rigid("ball", rb.RigidDisk((0.5, 0.5), 0.05), free)
    sim = lf.Simulation(b.build(), log=None)
    sim.run(steps=200)
    t = sim.state.t
    assert sim.state.rb_x[0] == pytest.approx([0.5 + t, 0.5 + 2 * t - 0.5 * 9.81 * t * t])
    angle = 3.0 * t
    c, s = math.cos(angle), math.sin(angle)
    assert sim.state.rb_Q[0].ravel() == pytest.approx([c, -s, s, c])


def test_free_torque_free_rotation_in_3d_keeps_angular_momentum():
    dx = 0.01
    b = lf.ModelBuilder(3, dx)
    b.add_box("block", (3, 3, 3), STEELISH)
    inertia = np.diag([1.0, 2.0, 3.0])
    b.add_rigid("box", rb.RigidBox((1, 1, 1), (1.2, 1.4, 1.6)),
                rb.Free(1.0, inertia, angular_velocity=(0.0, 1e3, 1.0)))  # fmt: skip
    sim = lf.Simulation(b.build(), log=None)
    Q0 = sim.state.rb_Q[0].copy()
    L0 = Q0 @ inertia @ Q0.T @ sim.state.rb_w[0]
    sim.run(steps=300)
    Q = sim.state.rb_Q[0]
    assert Q @ Q.T == pytest.approx(np.eye(3), abs=1e-12)
    assert Q @ inertia @ Q.T @ sim.state.rb_w[0] == pytest.approx(L0, rel=1e-9)


def test_free_disk_hits_a_floating_block_momentum_is_conserved_and_it_bounces():
    dx = 0.01
    b = lf.ModelBuilder(2, dx)
    b.add_box("block", (8, 4), STEELISH)
    R = 0.05
    free = rb.Free.uniform_disk(R, 7800.0, velocity=(0.0, -5.0))
    b.add_rigid("ball", rb.RigidDisk((4 * dx, 4 * dx + R + 0.001 * dx), R), free)
    m = b.build()
    sim = lf.Simulation(m, log=None)
    M = free.mass
    p0 = M * sim.state.rb_v[0] + (m.mass[:, None] * sim.state.v).sum(axis=0)
    seen = {"touched": False, "pulled": False}

    def watch(sim):
        fy = sim.state.f_rigid[:, 1]
        seen["touched"] |= bool(np.any(fy != 0))
        seen["pulled"] |= bool(np.any(fy > 0))  # the disk may only push the block down
        p = M * sim.state.rb_v[0] + (m.mass[:, None] * sim.state.v).sum(axis=0)
        assert p == pytest.approx(p0, abs=1e-9 * abs(p0[1]))

    sim.run(steps=2000, callback=watch)
    assert seen["touched"] and not seen["pulled"]
    assert sim.state.rb_v[0, 1] > -5.0  # slowed down by the block


# -- friction -----------------------------------------------------------------------------------
@pytest.mark.parametrize("mu,g_t", [(0.0, 5.0), (0.5, 8.0), (0.5, 3.0)])
def test_coulomb_friction_sticks_or_slides(mu, g_t):
    """A block on the floor under gravity g_n = 10 and a tangential g_t: it slides with
    a = g_t - mu g_n when g_t > mu g_n, and stays (no steady sliding) otherwise."""
    g_n = 10.0
    m = _block_on_half_space(2, n=3, friction=mu, conditions=[lf.BodyForce((g_t, -g_n))])
    sim = lf.Simulation(m, log=None)
    sim.run(steps=4000)
    T = sim.state.t
    v, v_y = sim.state.v.mean(axis=0)  # equal masses: momentum / mass
    # normal impulse over T from the vertical momentum: M v_y = J_n - M g_n T (the block
    # bounces on the penalty springs, so J_n is not exactly M g_n T)
    j_n = g_n * T + v_y
    if g_t > mu * g_n:  # sliding: the friction impulse is mu J_n, never more (Coulomb cap);
        # the stick springs re-stretch when the normal force rises, a little less meanwhile
        coulomb = g_t * T - mu * j_n
        assert coulomb * (1 - 1e-9) <= v <= coulomb * (1 + 5e-3)
    else:
        assert abs(v) < 0.01 * g_t * T
    assert np.all(np.isfinite(sim.state.rb_slip))


def test_friction_springs_start_unstretched_and_a_repeated_evaluation_changes_nothing():
    dx = 0.01
    m = _block_on_half_space(2, n=3, friction=0.5, gap=-0.01 * dx)  # pressed 1 % of dx
    sim = lf.Simulation(m, log=None)
    s = sim.state
    assert np.all(s.rb_slip == 0)  # no spurious slip from the first evaluation
    bottom = m.X[:, 1] < dx
    assert np.all(s.f_rigid[bottom, 1] > 0) and np.all(s.f_rigid[:, 0] == 0)
    s.u[:, 0] += 1e-4 * dx  # slide the block a little: the springs stretch against it
    sim.forces(s)
    f1 = s.f_rigid.copy()
    assert np.all(f1[bottom, 0] < 0)
    sim.forces(s)  # the same positions again: no new increment
    assert np.array_equal(s.f_rigid, f1)


# -- several deformable bodies, and self-contact ------------------------------------------------
def test_three_stacked_blocks_on_a_rigid_floor_pass_the_load_down():
    dx, sigma = 0.01, 1e8
    b = lf.ModelBuilder(2, dx)
    for k in range(3):
        b.add_box(f"b{k}", (4, 3), STEELISH, origin=(0.0, 3 * k * dx))
    b.add(lf.Traction(lf.face_region("top", 1, "max", 1, dx, body="b2"), (0.0, -sigma)))
    # the blocks are held sideways by rollers on their left faces (no rigid-body slip)
    for k in range(3):
        b.add(lf.roller(lf.face_region(f"left{k}", 0, "min", 1, dx, body=f"b{k}"), 0, 2))
    b.add_rigid("floor", rb.HalfSpace((0.0, 0.0), (0.0, 1.0)))
    sim = lf.Simulation(b.build(), log=None)
    assert sim.solve_static(tol=1e-8).converged
    R = lf.rigid_reaction(sim.model, sim.state, "floor")
    assert R[1] == pytest.approx(-sigma * 4 * dx, rel=1e-6)
    # each interface carries the whole load through the unlinked-particle repulsion: the top
    # row of block k-1 is pushed down by block k only
    for k in (1, 2):
        m = sim.model
        row = (m.body_of == k - 1) & (m.X[:, 1] > (3 * k - 1) * dx)
        assert -sim.state.f_contact[row, 1].sum() == pytest.approx(sigma * 4 * dx, rel=1e-6)


def _fold(contact_stiffness):
    """A C-shaped strip whose upper arm tip is driven 2 dx down onto its lower arm (the slot
    is 1 dx): the closest approach [m] of the two arms' particles, and the contact forces."""
    dx = 0.01
    pts = lf.core.fill(lf.Box((0, 0), (12 * dx, 7 * dx)), dx)
    slot = (pts[:, 0] > 3 * dx) & (pts[:, 1] > 3 * dx) & (pts[:, 1] < 4 * dx)
    b = lf.ModelBuilder(2, dx)
    b.add_points("c", pts[~slot], STEELISH)
    b.add(lf.fixed(lf.box_region("lower", (0, 0), (12 * dx, 1 * dx)), 2))
    b.add(lf.Velocity(lf.box_region("tip", (10 * dx, 6 * dx), (12 * dx, 7 * dx)), (0.0, -10.0)))
    m = b.build(lf.SolidOptions(contact_stiffness=contact_stiffness))
    upper = (m.X[:, 0] > 3 * dx) & (m.X[:, 1] > 4 * dx)
    lower = (m.X[:, 0] > 3 * dx) & (m.X[:, 1] < 3 * dx)
    sim = lf.Simulation(m, log=None)
    sim.run(steps=int(round(2.0 * dx / 10.0 / sim.dt)))
    assert np.all(np.isfinite(sim.state.u))
    x = sim.state.positions(m.X)
    gap = np.linalg.norm(x[upper][:, None, :] - x[lower][None, :, :], axis=-1).min()
    return gap / dx, np.abs(sim.state.f_contact[upper]).sum()


def test_a_body_folding_onto_itself_does_not_pass_through_itself():
    """The two arms of one body are unlinked across the slot, so they repel on overlap: the
    arm stops on the other. With the repulsion switched (nearly) off it goes through."""
    gap, force = _fold(1.0)
    assert gap > 0.75 and force > 0  # squeezed together (cube overlap < 0.25 dx), not through
    gap_off, _ = _fold(1e-6)
    assert gap_off < 0.5


def test_rollback_restores_the_rigid_state_too():
    dx = 0.01
    b = lf.ModelBuilder(2, dx)
    b.add_box("block", (4, 4), STEELISH)
    b.add_rigid("ball", rb.RigidDisk((1.0, 1.0), 0.1), rb.Free(1.0, 1.0, velocity=(0.0, -1.0)))
    sim = lf.Simulation(b.build(), log=None, check_every=10)
    sim.state.v[:] = 1e-3 * RNG.standard_normal(sim.state.v.shape)
    sim.run(steps=20)
    sim.dt *= 20  # bypass the input check to force an instability
    with pytest.raises(lf.SimulationError):
        sim.run(steps=400)
    s = sim.state  # rolled back: the free body's pose belongs to the rolled-back time
    assert s.rb_x[0] == pytest.approx([1.0, 1.0 - s.t], rel=1e-9)
