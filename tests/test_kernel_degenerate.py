"""The compiled 3-D kernel's double-double stage (`numba_kernel.kernel_dd_3d`, `kernel_dd_collinear_3d`).

Its primitives against Fractions and against `closure.exact.expansion.XF` (the same operations, bit
for bit); its verdicts against the exact path (`closure.core.decide.decide`) on every 3-D
three-contact generator family, the bench's near-degenerate workload, the degenerate mix and hostile
rows; and the share it decides (which fails if the stage is removed).
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest

pytest.importorskip("numba")

import closure  # noqa: E402
from closure.batch import driver  # noqa: E402
from closure.batch import numba_kernel as nb  # noqa: E402
from closure.contact import as_grasp  # noqa: E402
from closure.core.decide import decide  # noqa: E402
from closure.exact.expansion import XF  # noqa: E402
from closure.exact.filtered import UNDECIDED  # noqa: E402
from closure.exact.roundoff import SAFETY  # noqa: E402
from closure.studies.bench import workload  # noqa: E402
from closure.studies.scaling import mix  # noqa: E402
from closure.testing.generators import FAMILIES, cases, family_names  # noqa: E402

pytestmark = pytest.mark.numba

CODE = {"NO_EQUILIBRIUM": 0, "EQUILIBRIUM": 1, "FORCE_CLOSURE": 2}


# ---- the primitives -------------------------------------------------------------------------------

def _exact(x):
    h, lo, _ = x
    return Fraction(h) + Fraction(lo)


def _check(x, true):
    """x = (h, l, e) holds the real number `true` (a Fraction): within e, up to the factor SAFETY
    that covers the rounding of e itself (`roundoff.SAFETY`, as `XF.sign` applies it); its sign
    is never wrong."""
    h, lo, e = x
    if not (math.isfinite(h) and math.isfinite(lo) and math.isfinite(e)):
        assert nb._xsign(x) == UNDECIDED
        return
    assert abs(_exact(x) - true) <= Fraction(e) * Fraction(SAFETY)
    if e == 0.0:
        assert _exact(x) == true  # e == 0 only when exact
    s = nb._xsign(x)
    if s != UNDECIDED:
        assert s == (true > 0) - (true < 0)


def _values(rng, n):
    """Floats of mixed scales, with exact and near cancellations."""
    a = rng.standard_normal(n) * np.exp2(rng.integers(-60, 60, n))
    b = np.where(rng.random(n) < 0.3, np.nextafter(a, np.inf), rng.standard_normal(n))
    b = np.where(rng.random(n) < 0.1, -a, b)
    b = np.where(rng.random(n) < 0.05, 0.0, b)
    return a, b


def _xf(x):
    return XF(x[0], x[1], x[2])


def test_primitives_hold_the_exact_value_and_equal_xf():
    rng = np.random.default_rng(7)
    a, b = _values(rng, 3000)
    c, d = _values(rng, 3000)
    for i in range(len(a)):
        A, B, C, D = (nb._x(float(v[i])) for v in (a, b, c, d))
        fa, fb, fc, fd = (Fraction(float(v[i])) for v in (a, b, c, d))
        s = nb._xadd(A, B)
        _check(s, fa + fb)
        p = nb._xsub(nb._xmul(A, B), nb._xmul(C, D))  # a 2x2 minor: exact zeros and near-zeros
        _check(p, fa * fb - fc * fd)
        q = nb._xmul(p, nb._xadd(s, C))  # inexact operands: the propagated bounds
        if p[2] == 0.0 and s[2] == 0.0:  # exact operands: q holds their exact product
            _check(q, (fa * fb - fc * fd) * (fa + fb + fc))
        # bit for bit the Python stage's operations (the model of the bounds)
        x = _xf(A) * _xf(B) - _xf(C) * _xf(D)
        assert (x.h, x.l, x.e) == p
        y = x * (_xf(A) + _xf(B) + _xf(C))
        assert (y.h, y.l, y.e) == q


def test_products_of_inexact_values_hold_the_exact_value():
    rng = np.random.default_rng(8)
    for _ in range(2000):
        v = [float(x) for x in rng.standard_normal(6) * np.exp2(rng.integers(-30, 30, 6))]
        F = [Fraction(x) for x in v]
        m = nb._xsub(nb._xmul(nb._x(v[0]), nb._x(v[1])), nb._xmul(nb._x(v[2]), nb._x(v[3])))
        true_m = F[0] * F[1] - F[2] * F[3]
        _check(m, true_m)
        # m carries an error bound (or not): a product with it must hold every value m may stand for;
        # the true product of the true values is one of them
        k = nb._xmul(m, nb._xadd(nb._x(v[4]), nb._x(v[5])))
        _check(k, true_m * (F[4] + F[5]))
        k2 = nb._xmul(k, m)
        _check(k2, true_m * (F[4] + F[5]) * true_m)


def test_sqrt_holds_the_exact_root():
    rng = np.random.default_rng(9)
    for i in range(2000):
        v = abs(float(rng.standard_normal())) * 2.0 ** int(rng.integers(-40, 40))
        w = float(rng.standard_normal()) * 2.0 ** int(rng.integers(-40, 40))
        if i % 3 == 0:
            w = float(np.nextafter(v, -np.inf))
        x = nb._xsub(nb._xmul(nb._x(v), nb._x(v)), nb._xmul(nb._x(w), nb._x(w)))  # v^2 - w^2
        true = Fraction(v) ** 2 - Fraction(w) ** 2
        if true < 0:
            continue
        r = nb._xsqrt(x)
        ref = _xf(x).sqrt()
        assert (ref.h, ref.l, ref.e) == r
        h, lo, e = r
        if not math.isfinite(e):
            continue
        lo_b, hi_b = Fraction(h) + Fraction(lo) - Fraction(e), Fraction(h) + Fraction(lo) + Fraction(e)
        assert (lo_b <= 0 or lo_b * lo_b <= true) and true <= hi_b * hi_b
    # exact squares stay exact
    for k in range(1, 200):
        r = nb._xsqrt(nb._xmul(nb._x(k * 0.75), nb._x(k * 0.75)))
        assert r == (k * 0.75, 0.0, 0.0)


def test_sign_is_undecided_when_unsure_and_exact_zero_is_zero():
    assert nb._xsign((0.0, 0.0, 0.0)) == 0
    assert nb._xsign((1e-300, 0.0, 1e-300)) == UNDECIDED
    assert nb._xsign((math.inf, 0.0, 0.0)) == UNDECIDED
    assert nb._xsign((1.0, 0.0, math.nan)) == UNDECIDED
    z = nb._xsub(nb._xmul(nb._x(3.0), nb._x(0.1)), nb._xmul(nb._x(0.1), nb._x(3.0)))
    assert nb._xsign(z) == 0 and z[2] == 0.0


# ---- the verdicts ---------------------------------------------------------------------------------

@pytest.fixture(autouse=True, scope="module")
def _stages_ready():
    driver.prepare_stages()  # else each stage waits until the exact path has paid for its compile


def test_a_stage_that_would_compile_waits_until_the_exact_path_paid_for_it(monkeypatch):
    # the ski-rental rule (driver.DD_COMPILE_COST): while the double-double stage would compile, its
    # rows take the exact path and their CPU time is charged; once that reaches the compile's cost
    # the stage runs. Verdicts are the same either way.
    P, N, M = workload("near-degenerate", 30, 4)
    monkeypatch.setattr(driver, "_DD_READY", set())
    monkeypatch.setattr(driver, "_DD_SPENT", {"dd": 0.0, "collinear": 0.0})
    monkeypatch.setattr(driver, "_would_compile", lambda fn, args: True)
    deferred, d0 = driver.check_batch(P, N, M, return_filter=True)
    assert not d0.any() and driver._DD_SPENT["dd"] > 0 and not driver._DD_READY
    driver._DD_SPENT["dd"] = driver.DD_COMPILE_COST["dd"]  # paid
    codes, d1 = driver.check_batch(P, N, M, return_filter=True)
    assert "dd" in driver._DD_READY and d1.mean() >= 0.9
    assert np.array_equal(codes, deferred)


def test_the_exact_paths_time_is_charged_even_when_a_row_raises(monkeypatch):
    # else a process whose batches keep raising (an ExactnessLimit row, say) would never compile
    import time

    P, N, M = workload("near-degenerate", 10, 4)
    monkeypatch.setattr(driver, "_DD_READY", set())
    monkeypatch.setattr(driver, "_DD_SPENT", {"dd": 0.0, "collinear": 0.0})
    monkeypatch.setattr(driver, "_would_compile", lambda fn, args: True)

    def exact_rows(*args):
        t = time.process_time()
        while time.process_time() - t < 0.05:
            pass
        raise RuntimeError("a row raised")

    monkeypatch.setattr(driver, "exact_rows", exact_rows)
    with pytest.raises(RuntimeError):
        driver.check_batch(P, N, M)
    assert driver._DD_SPENT["dd"] >= 0.05 and driver._DD_SPENT["collinear"] == 0.0

def _stages(P, N, M):
    """(codes, ok after kernel_3d, ok after the double-double stage, zk) of the compiled kernels."""
    P, N, M = (np.ascontiguousarray(a, dtype=np.float64) for a in (P, N, M))
    n = len(P)
    codes, ok, bad, zk = np.zeros(n, np.int8), np.zeros(n, bool), np.zeros(n, bool), np.zeros(n, np.int8)
    nb.kernel_3d(P, N, M, codes, ok, bad, zk)
    ok_float = ok.copy()
    driver._double_double_3d(nb, P, N, M, codes, ok, bad, zk)
    return codes, ok_float, ok, zk


def _assert_equal_to_decide(P, N, M, min_share=None):
    codes, _, ok, zk = _stages(P, N, M)
    for k in np.flatnonzero(ok):
        v, _, det = decide(as_grasp(P[k], N[k], M[k]), certify=False)
        assert int(codes[k]) == CODE[v.name], k
        cones = det.get("cones")
        if cones is not None and det.get("contacts") == "triangle":  # zk: bit i a zero cone, 3 + i a ray
            for i in range(3):
                assert bool(zk[k] >> i & 1) == (cones[i] == "zero"), k
                assert bool(zk[k] >> (3 + i) & 1) == (cones[i] == "ray"), k
        else:
            assert zk[k] == nb.ZK_COLLINEAR, k
    if min_share is not None:
        assert ok.mean() >= min_share
    return ok


FAMILIES_3D = [f for f in family_names((3,)) if FAMILIES[f].dim == 3]


@pytest.mark.parametrize("family", FAMILIES_3D)
def test_codes_equal_decide_on_every_3d_family(family):
    P, N, M = cases(family, 3, 0, 40)
    _assert_equal_to_decide(P, N, M)


def test_near_degenerate_workload_in_the_kernel():
    P, N, M = workload("near-degenerate", 100, 0)
    codes, ok_float, ok, _ = _stages(P, N, M)
    assert not ok_float.any()  # the float bounds decide none of them ...
    assert ok.mean() >= 0.95  # ... the double-double stage nearly all (fails without it)
    _assert_equal_to_decide(P, N, M)


def test_degenerate_mix_in_the_kernel():
    P, N, M, labels = mix(25, 1)
    ok = _assert_equal_to_decide(P, N, M)
    assert ok.mean() >= 0.95
    before = dict(driver.KERNEL_STAGES)
    _, decided = driver.check_batch(P, N, M, return_filter=True)
    assert np.array_equal(decided, ok)
    got = {k: driver.KERNEL_STAGES[k] - before[k] for k in before}
    assert got["float"] + got["double_double"] == int(ok.sum()) and got["double_double"] > 0


def _ulp(rng, A):
    out = A.copy()
    idx = tuple(rng.integers(0, s) for s in A.shape)
    out[idx] = np.nextafter(out[idx], np.inf if rng.random() < 0.5 else -np.inf)
    return out


def _hostile(seed=5, n=12):
    rng = np.random.default_rng(seed)
    rows = []
    for fam in ("marginal-3d", "tangent-plane-3d", "collinear-3d", "coincident-3d"):
        P, N, M = cases(fam, seed, 0, n)
        for k in range(n):
            p, q, m = P[k], N[k], M[k].copy()
            rows.append((_ulp(rng, p), q, m))  # 1-ulp changes
            rows.append((p, _ulp(rng, q), m))
            rows.append((p * 2.0 ** 500, q, m))  # scales 2^+-500 (exact)
            rows.append((p * 2.0 ** -500, q * 2.0 ** 500, m))
            rows.append((p * 2.0 ** -1060, q, m))  # subnormal points (exact for these dyadics)
            for mu in (0.0, 5e-324, 1e300):
                m2 = m.copy()
                m2[k % 3] = mu
                rows.append((p, q, m2))
    P, N, M = (np.array([r[i] for r in rows]) for i in range(3))
    return P, N, M


def test_hostile_rows_equal_decide():
    P, N, M = _hostile()
    ok = _assert_equal_to_decide(P, N, M)
    assert ok.mean() > 0.5


def test_check_batch_verdicts_equal_the_numpy_kernel_on_degenerate_rows():
    P, N, M, _ = mix(10, 2)
    a = driver.check_batch(P, N, M, kernel="numba")
    b = driver.check_batch(P, N, M, kernel="numpy")
    assert np.array_equal(a, b)


def _collinear_rows(P, N, M):
    """(c, n, mu, j, r, s_r) of each row with contacts on a line, not all at one point (as `_dd_collinear`)."""
    for k in range(len(P)):
        c, n, mu = P[k], N[k], M[k]
        j = next((q for q in (1, 2) if not np.array_equal(c[q], c[0])), 0)
        if j == 0:
            continue
        r = 3 - j if j == 1 else 1
        ell = c[j] - c[0]
        s_r = float((c[r] - c[0]) @ ell / (ell @ ell))
        yield k, c, n, mu, j, r, s_r


def test_plane_search_proves_only_equilibria_and_more_than_the_walk():
    # `_plane_forces`: internal forces off the line lie in one plane through it, so an angle and
    # the forces' parts along the line remain. Every row it proves is an equilibrium by the exact
    # path, and it proves rows the perceptron walk (the stage before it) leaves to Python.
    P, N, M = cases("collinear-3d", 4, 0, 400)
    proved = walk_misses = 0
    for k, c, n, mu, j, r, s_r in _collinear_rows(P, N, M):
        got, best = nb._plane_forces(c, n, mu, j, r, s_r)
        if got:
            proved += 1
            v, _, _ = decide(as_grasp(c, n, mu), certify=False)
            assert v.name == "EQUILIBRIUM", k
            walk_misses += not nb._walked_forces(c, n, mu, j, r, s_r)
        else:
            assert not best > 1e-3, k  # a clear margin is always proved
    assert proved > 50 and walk_misses > 10


def test_barrier_proves_only_separations_and_more_than_the_walk():
    # `_barrier_wrench`: Newton steps of a log barrier for the widest margin of h_i = a + s_i b in
    # the dual cones. Every row it proves (1) is NO_EQUILIBRIUM by the exact path; where it says
    # none (0) the exact path finds an equilibrium or the walk finds no separator either; and it
    # proves rows whose margins the perceptron walk does not reach.
    P, N, M, _ = mix(150, 6, families=("collinear-3d", "coincident-3d"))
    out = np.zeros(6)
    proved = beyond_walk = 0
    for k in range(len(P)):
        c, n, mu = P[k], N[k], M[k]
        coincident = bool(np.array_equal(c[0], c[1]) and np.array_equal(c[0], c[2]))
        if coincident:
            ell, s = np.ones(3), np.zeros(3)
        else:
            j = 1 if not np.array_equal(c[1], c[0]) else 2
            ell = c[j] - c[0]
            s = np.array([(c[i] - c[0]) @ ell / (ell @ ell) for i in range(3)])
        got = nb._barrier_wrench(c, n, mu, ell, s, coincident, out)
        walked = nb._walked_wrench(c, n, mu, ell, s, coincident, out)
        if got == 1:
            proved += 1
            beyond_walk += not walked
            v, _, _ = decide(as_grasp(c, n, mu), certify=False)
            assert v.name == "NO_EQUILIBRIUM", k
        elif got == 0:
            assert not walked, k
    assert proved > 100 and beyond_walk > 0


def test_barrier_says_none_only_beyond_its_smoothing():
    # a thin separator: with |h| smoothed to sqrt(|h|^2 + 1e-8) the barrier's margin was negative and
    # it said "none", so the walk that proves the row was skipped and the row went to the exact path;
    # its "none" must allow for the smoothing (now 1e-16) and mean "no separator the walk could prove"
    c = np.array([[-1.648136034455486e-07, -0.0010976009438528268, 9.6969563006867e-10],
                  [2.1303289182229143e-13, -0.0010976009438528268, 9.6969563006867e-10],
                  [5.619470922165507e-10, -0.0010976009438528268, 9.6969563006867e-10]])
    n = np.array([[1.0000398592960387, 2.0869858805814572e-05, 7.1073545868558e-05],
                  [-0.9999849513700165, 1.5727587246947156e-05, -1.4567744074160569e-05],
                  [-87486862.12551542, -5.241091195103266e-09, 0.0009590276740830639]])
    mu = np.array([1.0000007223258594e-08, 1.000000355240092, 1.000000631775725e-08])
    codes, ok = np.zeros(1, np.int8), np.zeros(1, bool)
    nb.kernel_dd_collinear_3d(c[None], n[None], mu[None], np.zeros(1, np.int64), codes, ok)
    assert ok[0] and codes[0] == CODE["NO_EQUILIBRIUM"]
    assert decide(as_grasp(c, n, mu), certify=False)[0].name == "NO_EQUILIBRIUM"


def test_a_zero_pyramid_facet_raises_no_warning():
    # a contact's cone so thin (mu 4e-29 beside normals of 1e-27 and 8.6e19) that adjacent pyramid
    # edges are equal in floats: the facet between them is zero, and scaling it warned
    import warnings

    P = np.array([[-5.938390390257732e+26, 5151.34923583245, 2.2042724838461274e-22],
                  [280.9457654968144, 5151.34923583245, 2.2042724838461274e-22],
                  [-1389179.219954607, 5151.34923583245, 2.2042724838461274e-22]])
    N = np.array([[-1.0383703248953058, 0.00010426690850613, 7.15874406108187e-12],
                  [1.4990333110701566, -3.1971454325896358e-27, -5.9223306504028896e-05],
                  [-2.2908043560533663e-24, 8.567030433014428e+19, 1.7930990758263653e-08]])
    M = np.array([4.0497026324516317e-29, 3.5398116082634843, 0.19134640113393608])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = driver.check_batch(P[None], N[None], M[None])
        assert int(got[0]) == CODE[closure.check(P, N, M).verdict.name]
