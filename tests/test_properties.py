"""Properties every verdict must have (hypothesis)."""

import numpy as np
from hypothesis import HealthCheck, assume, event, given, settings
from hypothesis import strategies as st

import closure
from strategies import ROTATIONS, grasps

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
        # known gap (closure.collinear): an exactly marginal collinear grasp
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
