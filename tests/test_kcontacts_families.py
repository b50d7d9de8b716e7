"""The k-contact families (2, 4, 5, 6 contacts) make what they claim, checked exactly with Fractions;
objects sample k contacts; strategies build exact k-contact grasps; the default campaign is the
three-contact one it always was (docs/design.md, section "The harness and campaigns")."""

from __future__ import annotations

from fractions import Fraction as F

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import closure
from closure.testing import generators as G
from closure.testing.fuzz.settings import plan
from closure.testing.objects import Box, Cylinder, Polygon, Sphere
from closure.testing.strategies import contact_grasps, extra_contacts, families, grasps

#: the default campaign's families, in order (README and CI count on them)
THREE = ["random-3d", "random-2d", "box", "cone", "cylinder", "sphere", "mesh", "marginal-2d", "marginal-3d",
         "parallel-2d", "parallel-3d", "collinear-2d", "collinear-3d", "coincident-2d", "coincident-3d",
         "frictionless-2d", "frictionless-3d", "concurrent-2d", "edge-in-cone-2d", "tangent-plane-3d", "huge-2d",
         "tiny-2d", "huge-3d", "tiny-3d", "near-marginal-2d", "near-marginal-3d", "near-concurrent-2d"]


def fr(v):
    return [F(float(x)) for x in v]


def dot(a, b):
    return sum((x * y for x, y in zip(a, b)), F(0))


def test_default_campaign_is_the_three_contact_one():
    assert G.family_names((3,)) == THREE
    assert G.family_names(3) == THREE
    specs = plan(900, 0, G.family_names((3,)), 25)
    assert sum(s["count"] for s in specs) == 900 and len(specs) == 54
    assert families() == THREE and set(families(contacts=None)) == set(G.FAMILIES)


def test_k_contact_families_are_named_and_selectable():
    for name, f in G.FAMILIES.items():
        if f.contacts != 3:
            assert name.endswith(f"-k{f.contacts}"), name
    assert G.CONTACT_COUNTS == (2, 4, 5, 6)
    for k in G.CONTACT_COUNTS:
        names = G.family_names(k)
        kinds = {n.rsplit("-k", 1)[0] for n in names}
        assert {"random-2d", "random-3d", "box", "cone", "cylinder", "sphere", "mesh", "marginal-2d",
                "marginal-3d", "parallel-2d", "parallel-3d", "frictionless-2d", "frictionless-3d"} <= kinds, k
        if k >= 4:
            assert {"coplanar-3d", "marginal-plus-2d", "marginal-plus-3d"} <= kinds
    assert {"antipodal-2d-k2", "antipodal-3d-k2"} <= set(G.family_names(2))
    mixed = G.family_names((2, 3, 4))
    assert [n for n in mixed if G.FAMILIES[n].contacts == 3] == THREE


@pytest.mark.parametrize("name", [n for n, f in G.FAMILIES.items() if f.contacts != 3])
def test_k_families_deterministic_and_shaped(name):
    f = G.FAMILIES[name]
    a, b = G.case(name, 3, 17), G.case(name, 3, 17)
    for x, y in zip(a, b):
        assert np.array_equal(x, y)
    P, N, M = G.cases(name, 3, 0, 6)
    assert P.shape == (6, f.contacts, f.dim) and N.shape == P.shape and M.shape == (6, f.contacts)
    assert np.isfinite(P).all() and np.isfinite(N).all() and (M >= 0).all()
    assert np.abs(N).sum(axis=2).min() > 0  # no zero normal
    for i in range(len(P)):
        closure.contact.as_grasp(P[i], N[i], M[i])  # valid input


def test_three_contact_surfaces_unchanged_by_the_contacts_option():
    rng_a, rng_b = np.random.default_rng(5), np.random.default_rng(5)
    a = Box(3.0).sample_grasps(20, rng_a)
    b = Box(3.0).sample_grasps(20, rng_b, contacts=3)
    for x, y in zip(a, b):
        assert np.array_equal(x, y)


@pytest.mark.parametrize("obj", [Box(3.0), Cylinder(1.0, 3.0), Sphere(1.0), Polygon([[0, 0], [2, 0], [2, 1], [0, 1]])],
                         ids=["box", "cylinder", "sphere", "square"])
@pytest.mark.parametrize("k", [2, 4, 6, 16])
def test_objects_sample_k_contacts_on_their_surface(obj, k):
    P, N, L = obj.sample_grasps(50, np.random.default_rng(k), contacts=k)
    assert P.shape == (50, k, obj.dim) and N.shape == P.shape and L.shape == (50, k)
    assert np.allclose(obj.distance(P.reshape(-1, obj.dim)), 0, atol=1e-12)
    assert np.allclose(np.linalg.norm(N, axis=2), 1)


@pytest.mark.parametrize("bad", [1, 17, 2.0, True, "4"])
def test_objects_refuse_bad_contact_counts(bad):
    with pytest.raises(closure.InvalidGrasp, match="contacts is"):
        Box(1.0).sample_grasps(3, 0, contacts=bad)


# ---- exactly what each degenerate family claims, with Fractions --------------------------------

def _edges_2d(n, mu):
    n, mu = fr(n), F(float(mu))
    t = [-n[1], n[0]]
    return [[n[0] + mu * t[0], n[1] + mu * t[1]], [n[0] - mu * t[0], n[1] - mu * t[1]]] if mu else [n]


def _cone_in_halfspace(n, mu, u):
    """{f : |f_t| <= mu f.n} lies in {f : u . f >= 0}, exactly (an independent form of the test: the
    smallest u . f over the cone's unit-normal section is u.n - mu |u_t| >= 0)."""
    n, u, mu = fr(n), [F(x) for x in u], F(float(mu))
    un, nn, uu = dot(u, n), dot(n, n), dot(u, u)
    ut2 = uu - un * un / nn  # |u_t|^2 for the unit normal
    return un >= 0 and un * un >= mu * mu * ut2 * nn


def _on_boundary(f, n, mu):
    f, n, mu = fr(f), fr(n), F(float(mu))
    return dot(f, n) > 0 and dot(f, n) ** 2 * (1 + mu * mu) == dot(f, f) * dot(n, n)


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("k", [2, 4, 5, 6])
def test_marginal_k_is_exactly_marginal(d, k):
    for i in range(40):
        draw = G.RngDraw(np.random.default_rng([d, k, i]))
        P, N, M, u = G.marginal_k_raw(draw, d, k)
        Pf = [fr(p) for p in P]
        # the squeeze: f0 = x at contact 0, f1 = -x at contact 1 = (L, 0, ...): zero force and torque
        x = [F(1)] + [F(0)] * (d - 1)
        assert Pf[0] == [F(0)] * d and Pf[1][1:] == [F(0)] * (d - 1) and Pf[1][0] > 0
        assert _on_boundary(x, N[0], M[0]) and _on_boundary([-c for c in x], N[1], M[1])
        # the pure force (u, 0) weakly separates: every cone in u . f >= 0, the pair's touching it
        assert dot([F(c) for c in u], x) == 0
        for j in range(k):
            assert _cone_in_halfspace(N[j], M[j], u), (i, j)
        if d == 2:  # the same in the plane by the cones' two edges
            for j in range(k):
                assert all(dot([F(c) for c in u], e) >= 0 for e in _edges_2d(N[j], M[j]))


def test_marginal_family_is_the_raw_grasp_moved_exactly():
    # after the motion the squeeze still lies exactly on both cone boundaries, for some pair
    for name in ("marginal-2d-k4", "marginal-3d-k5", "marginal-2d-k2", "marginal-3d-k6"):
        for i in range(20):
            P, N, M = G.case(name, 1, i)
            pairs = [(a, b) for a in range(len(P)) for b in range(len(P)) if a != b
                     and _on_boundary(P[b] - P[a], N[a], M[a]) and _on_boundary(P[a] - P[b], N[b], M[b])]
            assert pairs, (name, i)


def _ratio2(P, N):
    """(tangential / axial)^2 of the segment from contact 0 to 1 against normal 0, exactly."""
    d, n = fr(P[1] - P[0]), fr(N[0])
    a = dot(d, n)
    return (dot(d, d) * dot(n, n) - a * a) / (a * a), a


@pytest.mark.parametrize("d", [2, 3])
def test_antipodal_pairs(d):
    seen = set()
    for i in range(120):
        P, N, M = G.case(f"antipodal-{d}d-k2", 0, i)
        n0, n1 = fr(N[0]), fr(N[1])
        # antiparallel normals: n1 = -c n0, c > 0
        c = n1[next(j for j in range(d) if n0[j])] / n0[next(j for j in range(d) if n0[j])]
        assert c < 0 and all(b == c * a for a, b in zip(n0, n1))
        r2, a = _ratio2(P, N)
        mu2 = F(float(M[0])) ** 2
        assert a > 0 and M[0] == M[1]
        seen.add("inside" if r2 < mu2 else "boundary" if r2 == mu2 else "outside")
    assert seen == {"inside", "boundary", "outside"}


def test_antipodal_expected_verdicts():
    # what check must answer (exact): 2-D inside both cones with friction: force closure; on the
    # boundaries, or frictionless along the line: equilibrium; outside: no equilibrium; 3-D: never
    # force closure
    for d in (2, 3):
        for i in range(40):
            P, N, M = G.case(f"antipodal-{d}d-k2", 0, i)
            r2, _ = _ratio2(P, N)
            mu2 = F(float(M[0])) ** 2
            want = "NO_EQUILIBRIUM" if r2 > mu2 else ("FORCE_CLOSURE" if (d == 2 and r2 < mu2) else "EQUILIBRIUM")
            if _core_takes_k():
                assert closure.check(P, N, M).verdict.name == want, (d, i)


def test_marginal_plus_has_a_marginal_three_contact_subset():
    for name in ("marginal-plus-2d-k4", "marginal-plus-3d-k5", "marginal-plus-2d-k6"):
        for i in range(20):
            P, N, M = G.case(name, 2, i)
            k = len(P)
            assert any(_on_boundary(P[b] - P[a], N[a], M[a]) and _on_boundary(P[a] - P[b], N[b], M[b])
                       for a in range(k) for b in range(k) if a != b), (name, i)


@pytest.mark.parametrize("k", [4, 5, 6])
def test_coplanar_and_parallel(k):
    for i in range(20):
        P, N, M = G.case(f"coplanar-3d-k{k}", 0, i)
        assert any(len(set(P[:, ax])) == 1 for ax in range(3))  # the plane is an axis plane after the motion
        for d in (2, 3):
            P, N, M = G.case(f"parallel-{d}d-k{k}", 0, i)
            for j in range(1, k):
                a, b = fr(N[0]), fr(N[j])
                assert all(a[p] * b[q] == a[q] * b[p] for p in range(d) for q in range(d))


# ---- strategies ---------------------------------------------------------------------------------

@settings(max_examples=40, deadline=None)
@given(contact_grasps(dim=2))
def test_contact_grasps_are_exact_valid_inputs(g):
    P, N, M = g
    k = len(P)
    assert 2 <= k <= 6 and P.shape == (k, 2) and N.shape == (k, 2) and M.shape == (k,)
    assert all(float(x) * 4 == int(float(x) * 4) for x in P.ravel())  # quarters: exact
    assert np.abs(N).sum(axis=1).min() > 0


@settings(max_examples=30, deadline=None)
@given(contact_grasps(contacts=4, dim=3).flatmap(lambda g: extra_contacts(g, 2)))
def test_extra_contacts(g):
    P, N, M = g
    assert P.shape == (6, 3) and M.shape == (6,)


@settings(max_examples=30, deadline=None)
@given(st.sampled_from([2, 4, 5, 6]).flatmap(lambda k: grasps(contacts=k)))
def test_family_strategies_take_contacts(g):
    P, N, M = g
    assert len(P) in (2, 4, 5, 6) and P.shape[0] == N.shape[0] == M.shape[0]


def _core_takes_k():
    try:
        closure.check([[0.0, 0.0], [1.0, 0.0]], [[1.0, 0.0], [-1.0, 0.0]], 0.5)
    except closure.InvalidGrasp:
        return False
    return True


@pytest.mark.skipif(not _core_takes_k(), reason="closure.check does not decide k != 3 contacts in this tree")
@pytest.mark.parametrize("name", [n for n, f in G.FAMILIES.items() if f.contacts != 3 and n.startswith("marginal-")
                                  and not n.startswith("marginal-plus")])
def test_marginal_k_families_are_equilibria(name):
    P, N, M = G.cases(name, 4, 0, 15)
    for i in range(len(P)):
        assert closure.check(P[i], N[i], M[i]).verdict == closure.Verdict.EQUILIBRIUM, (name, i)


# ---- campaigns ----------------------------------------------------------------------------------

def test_fuzz_contacts_option_selects_families(tmp_path, monkeypatch):
    from closure import cli as C
    from closure.testing import fuzz as Fz

    seen = {}

    def fake(out, **kw):
        seen.update(kw)
        raise SystemExit(0)

    monkeypatch.setattr(Fz, "campaign", fake)
    with pytest.raises(SystemExit):
        C.main(["fuzz", "--out", str(tmp_path / "a"), "--quiet"])
    assert [f for f in seen["families"]] == [f for f in THREE if f != "mesh" or "mesh" in seen["families"]]
    assert seen["n"] == 900
    with pytest.raises(SystemExit):
        C.main(["fuzz", "--out", str(tmp_path / "b"), "--quiet", "--contacts", "2,3,4"])
    ks = {G.FAMILIES[f].contacts for f in seen["families"]}
    assert ks == {2, 3, 4}
    assert C.main(["fuzz", "--out", str(tmp_path / "c"), "--contacts", "7"]) == 2
    with pytest.raises(SystemExit) as stop:  # argparse's own usage error
        C.main(["fuzz", "--out", str(tmp_path / "c"), "--contacts", "two"])
    assert stop.value.code == 2


@pytest.mark.skipif(not _core_takes_k(), reason="closure.check does not decide k != 3 contacts in this tree")
def test_a_mixed_contact_campaign(tmp_path):
    from closure.testing import fuzz as Fz

    fams = ["antipodal-2d-k2", "random-2d", "marginal-2d-k4", "marginal-plus-3d-k4", "random-3d-k5"]
    s = Fz.campaign(str(tmp_path / "c"), n=40, families=fams, methods=["check", "batch-numpy", "paper",
                    "plain-float", "socp", "hull-inner", "lp"], shard_size=4, progress=False)
    assert s["cases"] == 40
    assert s["findings"]["certified"] == 0 and s["findings"]["oracle"] == 0, s["disagreements"]
    assert s["findings"]["no_truth"] == 0
