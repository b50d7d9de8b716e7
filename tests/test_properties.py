"""Properties every verdict must have (hypothesis)."""

import numpy as np
from hypothesis import HealthCheck, assume, event, given, settings
from hypothesis import strategies as st
from strategies import ROTATIONS, grasps

import closure

SETTINGS = settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def verdict(p, n, mu):
    return closure.check(p, n, mu).verdict


@SETTINGS
@given(grasps())
def test_every_certificate_verifies(g):
    p, n, mu = g
    r = closure.check(p, n, mu)
    assert r.certified
    assert closure.verify(p, n, mu, r.certificate)


@SETTINGS
@given(grasps(), st.data())
def test_rigid_motion_invariance(g, data):
    p, n, mu = g
    d = p.shape[1]
    R = data.draw(st.sampled_from(ROTATIONS[d]))
    shift = np.array(data.draw(st.lists(st.integers(-16, 16), min_size=d, max_size=d))) / 8
    assert verdict(p @ R.T + shift, n @ R.T, mu) == verdict(p, n, mu)


@SETTINGS
@given(grasps(), st.permutations([0, 1, 2]))
def test_permutation_invariance(g, perm):
    p, n, mu = g
    mu_p = [mu[i] for i in perm] if isinstance(mu, list) else mu
    assert verdict(p[perm], n[perm], mu_p) == verdict(p, n, mu)


@SETTINGS
@given(grasps(), st.lists(st.integers(-6, 6), min_size=3, max_size=3), st.integers(-20, 20))
def test_scaling_invariance(g, normal_exps, object_exp):
    p, n, mu = g
    n2 = n * (2.0 ** np.array(normal_exps, dtype=float))[:, None]
    p2 = p * 2.0 ** object_exp
    assert verdict(p2, n2, mu) == verdict(p, n, mu)


@SETTINGS
@given(grasps(), st.lists(st.sampled_from([0.0, 0.125, 0.5, 1.0]), min_size=3, max_size=3))
def test_monotone_in_friction(g, extra):
    p, n, mu = g
    mus = np.broadcast_to(np.asarray(mu, dtype=float), (3,))
    more = mus + np.array(extra)
    assert verdict(p, n, more) >= verdict(p, n, list(mus))


@SETTINGS
@given(grasps(d=2))
def test_lift_to_3d_agrees(g):
    p, n, mu = g
    assume(closure.check(p, n, mu).details["contacts"] == "triangle")
    v2 = verdict(p, n, mu)
    p3, n3 = np.c_[p, np.zeros(3)], np.c_[n, np.zeros(3)]
    v3 = verdict(p3, n3, mu)
    frictionless = np.any(np.asarray(mu) == 0.0)
    # A frictionless contact spans only its normal: in 3-D that leaves no
    # moment about the line through the other two contacts, so the lift of a
    # planar force-closure grasp with one is in equilibrium only.
    expected = min(v2, closure.Verdict.EQUILIBRIUM) if frictionless else v2
    assert v3 == expected


@SETTINGS
@given(grasps(d=3, collinear=True))
def test_collinear_contacts_in_3d_are_never_fc(g):
    p, n, mu = g
    try:
        r = closure.check(p, n, mu)
    except closure.ExactnessLimit:
        # known gap (closure.core.collinear): an exactly marginal collinear grasp
        # whose evidence the search does not reach; never a guessed verdict
        event("collinear: exactness limit")
        return
    assert r.verdict != closure.Verdict.FORCE_CLOSURE
    assert closure.verify(p, n, mu, r.certificate)


@SETTINGS
@given(grasps(d=2, collinear=True))
def test_collinear_contacts_in_2d_verify(g):
    p, n, mu = g
    r = closure.check(p, n, mu)
    assert closure.verify(p, n, mu, r.certificate)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from([2, 3]))
def test_random_float_grasps_verify(seed, d):
    rng = np.random.default_rng(seed)
    p, n = rng.standard_normal((3, d)), rng.standard_normal((3, d))
    mu = float(rng.uniform(0, 1.5))
    r = closure.check(p, n, mu)
    assert closure.verify(p, n, mu, r.certificate)


# ---- exactly marginal families, built on dyadic coordinates -----------------

IN_PLANE_UNITS = [(1, 0), (0, 1), (-1, 0), (0, -1), (3, 4), (-4, 3), (4, -3), (-3, -4)]  # integer lengths 1 and 5


@SETTINGS
@given(grasps(d=2), st.integers(0, 2), st.sampled_from(IN_PLANE_UNITS), st.sampled_from([0.25, 0.5, 1.0]),
       st.sampled_from([1.0, -1.0]), st.integers(1, 4))
def test_tangent_contact_plane_is_never_fc(g, k, m, mu, side, scale):
    """n_k leaves the plane z = 0 at exactly the friction angle: tan(beta) = mu,
    so the plane touches K_k along one ray (the projection of n_k). A force on
    the boundary of K_k is never strictly inside: no force closure."""
    p, n, _ = g
    assume(abs((p[1, 0] - p[0, 0]) * (p[2, 1] - p[0, 1]) - (p[1, 1] - p[0, 1]) * (p[2, 0] - p[0, 0])) > 0)
    length = 1.0 if abs(m[0]) + abs(m[1]) == 1 else 5.0
    p3 = np.c_[p, np.zeros(3)]
    n3 = np.c_[n, np.zeros(3)]
    n3[k] = [scale * m[0], scale * m[1], side * mu * scale * length]
    mus = [0.5, 0.5, 0.5]
    mus[k] = mu
    r = closure.check(p3, n3, mus)
    assert r.details["cones"][k] == "ray"
    assert r.verdict != closure.Verdict.FORCE_CLOSURE
    assert closure.verify(p3, n3, mus, r.certificate)


@SETTINGS
@given(st.integers(1, 8), st.lists(st.integers(-16, 16), min_size=2, max_size=2), st.lists(
    st.integers(-4, 4), min_size=2, max_size=2).filter(any), st.sampled_from([0.0, 0.5, 1.0]),
    st.sampled_from([1.0, -1.0]), st.sampled_from([1.0, -1.0]))
def test_marginal_squeeze_and_its_tilted_lift(k, third, n_third, mu3, s1, s2):
    """Contacts at (0,0) and (k,0) with mu = 3/4 and normals whose cone edges
    run exactly along the segment: the squeeze is exactly marginal, so the
    grasp is at least in equilibrium. Tilting both normals out of the plane by
    tan(beta) = 4/5 while raising mu to 5/4 leaves the planar cones unchanged
    (cos(theta) = cos(alpha)/cos(beta) = 4/5): the 3-D verdict is the 2-D one."""
    assume(third[1] != 0)
    p = [[0.0, 0.0], [float(k), 0.0], [third[0] / 4, third[1] / 4]]
    n = [[k, -0.75 * k], [-k, 0.75 * k], [float(x) for x in n_third]]  # d - (3/4)perp(d), and for -d
    mu = [0.75, 0.75, mu3]
    r2 = closure.check(p, n, mu)
    assert r2.verdict >= closure.Verdict.EQUILIBRIUM
    assert closure.verify(p, n, mu, r2.certificate)
    p3 = [q + [0.0] for q in p]
    n3 = [n[0] + [s1 * k], n[1] + [s2 * k], n[2] + [0.0]]  # |n_1| = 5k/4, so tan(beta) = 4/5
    mu3d = [1.25, 1.25, mu3]
    r3 = closure.check(p3, n3, mu3d)
    expected = min(r2.verdict, closure.Verdict.EQUILIBRIUM) if mu3 == 0.0 else r2.verdict
    assert r3.verdict == expected
    assert closure.verify(p3, n3, mu3d, r3.certificate)
