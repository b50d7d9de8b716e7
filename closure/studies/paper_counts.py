"""The paper's published force-closure counts beside the reproduction, and a study of the cone's.

Section IV of the paper reports, out of 10,000 random three-finger grasps: cube of side 3 at a
friction half-angle of 10 degrees, 284 force-closure grasps; cone of base radius 1 at 10 degrees,
33; at 20 degrees, 217 (`PUBLISHED`).

* `compare(k, n, k_paper)`: the two-sided test of a reproduction against a published count, both
  binomial samples: Barnard's unconditional test with the pooled z statistic (`barnard`), its
  nuisance rate maximised over a 1 - 1e-6 interval of the pooled rate (Berger and Boos), so p is
  never below 1e-6. Fisher's exact test conditions on the margins and is conservative; it is not
  used.
* `big_rates(n)`: the force-closure rate of the three published rows from `n` triples (chunked).
* `scan(...)`: the cone's force-closure count per 10,000 against its height (radius 1) at both
  angles, under each reading in `READINGS`; `fit(...)`: where each curve crosses the published
  count (interpolated, with the heights where the two 95% bands meet), and the height, if any,
  that fits both together; `confirm(...)`: one reading at one height on fresh triples, with the
  configuration classes of its force-closure grasps and, for a pyramid, its count at other turns.

Counts are exact verdicts of `check_batch`, or for the linearised readings the hull oracle's on
the pyramids (inexact by design; its UNKNOWN verdicts, inside its band, are counted as not force
closure and reported as `unknown`). Every sample is seeded.
"""

from __future__ import annotations

import math
from collections import Counter, namedtuple

import numpy as np

from closure.batch.driver import check_batch
from closure.testing.objects import Box, Cone

__all__ = ["PUBLISHED", "PAPER_N", "READINGS", "TEST", "paper_interval", "barnard", "compare", "big_rates",
           "scan", "fit", "crossings", "confirm", "figure"]

#: (experiment, friction half-angle in degrees) -> force-closure grasps out of PAPER_N (Section IV)
PUBLISHED = {("cube", 10): 284, ("cone", 10): 33, ("cone", 20): 217}
PAPER_N = 10_000
#: the rows in the order of every table: the cube, then the cone's two angles
ORDER = (("cube", 10), ("cone", 10), ("cone", 20))
#: Berger-Boos: the nuisance rate is searched over a 1 - GAMMA interval, and GAMMA is added to p
GAMMA = 1e-6
TEST = ("Barnard's unconditional test (pooled z), two-sided, nuisance rate maximised over its "
        "1 - 1e-6 interval (Berger-Boos)")

Reading = namedtuple("Reading", "sampling angle count model band meaning")
#: the readings of the paper's set-up a 2003 implementation may plausibly have used. sampling: area or
#: equal (per surface); angle: half or full (the apex angle); count: fc or fc+eq; model: exact, or
#: inner-m / outer-m (inscribed or circumscribed m-edge pyramids through the hull oracle, edges at
#: turn 0 of `oracles._common.frame`: t1 = unit(n x e_k), k = argmin |n_k|, t2 = n x t1); band: contacts
#: within this distance of the rim or apex rejected and drawn again (0: none)
READINGS = {
    "area": Reading("area", "half", "fc", "exact", 0.0,
                    "uniform by area, the angle a half-angle (the reproduction's reading)"),
    "equal": Reading("equal", "half", "fc", "exact", 0.0, "base or lateral surface with probability 1/2 each"),
    "apex-angle": Reading("area", "full", "fc", "exact", 0.0,
                          "the angle read as the full apex angle (half-angle 5 and 10)"),
    "equilibria-as-fc": Reading("area", "half", "fc+eq", "exact", 0.0, "EQUILIBRIUM grasps counted as force closure"),
    "pyramid-4": Reading("area", "half", "fc", "inner-4", 0.0,
                         "friction cones linearised as inscribed 4-edge pyramids"),
    "pyramid-8": Reading("area", "half", "fc", "inner-8", 0.0,
                         "friction cones linearised as inscribed 8-edge pyramids"),
    "pyramid-4-outer": Reading("area", "half", "fc", "outer-4", 0.0, "circumscribed 4-edge pyramids (a larger cone)"),
    **{f"no-rim-apex-{d:g}": Reading("area", "half", "fc", "exact", d,
                                      f"contacts within {d:g} of the rim or apex rejected and drawn again")
       for d in (0.02, 0.05, 0.1, 0.2)},
}


def _interval(k, n, level=0.95):
    from scipy.stats import binomtest

    ci = binomtest(int(k), int(n)).proportion_ci(confidence_level=level, method="exact")
    return float(ci.low), float(ci.high)


def paper_interval(key) -> tuple:
    """The 95% Clopper-Pearson interval of a published count, per PAPER_N (cone 10: about 23 to 46)."""
    lo, hi = _interval(PUBLISHED[key], PAPER_N)
    return PAPER_N * lo, PAPER_N * hi


def _z2(x1, n1, x2, n2):
    """Squared pooled z statistic of x1 of n1 against x2 of n2 (arrays; 0 where the pooled rate is 0 or 1)."""
    p = (x1 + x2) / (n1 + n2)
    v = p * (1 - p) * (1 / n1 + 1 / n2)
    d = x1 / n1 - x2 / n2
    safe = np.where(v > 0, v, 1.0)
    return np.where(v > 0, d * d / safe, 0.0)


def _tail(pi, z2, n1, n2):
    """P(Z^2 >= z2) when both samples have rate pi. For fixed x2, Z^2 >= z2 is a quadratic inequality in
    x1 with positive leading coefficient, so it rejects x1 <= a or x1 >= b (the region is convex)."""
    from scipy.stats import binom

    lo2, hi2 = int(binom.ppf(1e-18, n2, pi)), int(binom.isf(1e-18, n2, pi))
    x2 = np.arange(max(lo2 - 1, 0), min(hi2 + 1, n2) + 1, dtype=float)
    w = binom.pmf(x2, n2, pi)
    N = n1 + n2
    thr = z2 * (1 - 1e-9)  # ties: a table as extreme as the observed one rejects
    c = thr * (1 / n1 + 1 / n2)
    A = 1 / n1 ** 2 + c / N ** 2
    B = -2 * x2 / (n1 * n2) - c / N + 2 * c * x2 / N ** 2
    C = (x2 / n2) ** 2 - c * x2 / N + c * x2 ** 2 / N ** 2
    disc = B * B - 4 * A * C
    sq = np.sqrt(np.maximum(disc, 0.0))
    a, b = np.floor((-B - sq) / (2 * A)), np.ceil((-B + sq) / (2 * A))
    for _ in range(2):  # the roots are rounded: settle a and b on the statistic itself
        a = np.where(_z2(a, n1, x2, n2) >= thr, a, a - 1)
        a = np.where(_z2(a + 1, n1, x2, n2) >= thr, a + 1, a)
        b = np.where(_z2(b, n1, x2, n2) >= thr, b, b + 1)
        b = np.where(_z2(b - 1, n1, x2, n2) >= thr, b - 1, b)
    pr = np.where(disc <= 0, 1.0, np.minimum(binom.cdf(a, n1, pi) + binom.sf(b - 1, n1, pi), 1.0))
    return float(np.sum(w * pr))


def barnard(k1, n1, k2, n2, gamma=GAMMA) -> float:
    """Two-sided p-value of Barnard's unconditional test (pooled z) of k1 of n1 against k2 of n2.

    The supremum over the common rate is taken over its 1 - gamma Clopper-Pearson interval and gamma
    is added (Berger and Boos 1994): over all of (0, 1) the supremum of two samples of very different
    size sits at rates far below the data, where one success in the small sample already rejects.
    With gamma = 0 and a wide interval this is scipy's barnard_exact(pooled=True) (tests check it).
    """
    from scipy.optimize import minimize_scalar

    k1, n1, k2, n2 = int(k1), int(n1), int(k2), int(n2)
    z2 = float(_z2(np.float64(k1), n1, np.float64(k2), n2))
    if z2 == 0.0:
        return 1.0
    if gamma > 0:
        lo, hi = _interval(k1 + k2, n1 + n2, 1 - gamma)
        lo, hi = max(lo, 1e-12), min(hi, 1 - 1e-12)
        grid = np.unique(np.r_[np.geomspace(lo, hi, 24), np.linspace(lo, hi, 12), (k1 + k2) / (n1 + n2)])
    else:  # the whole range; the tail is symmetric in pi <-> 1 - pi (swap successes and failures)
        grid = np.unique(np.r_[np.geomspace(1e-9, 0.5, 400), np.linspace(0.01, 0.5, 100)])
    vals = [_tail(p, z2, n1, n2) for p in grid]
    i = int(np.argmax(vals))
    a, b = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]
    best = vals[i]
    if b > a:
        r = minimize_scalar(lambda p: -_tail(p, z2, n1, n2), bounds=(a, b), method="bounded",
                            options={"xatol": 1e-4 * a})
        best = max(best, -float(r.fun))
    return float(min(1.0, best + gamma))


def compare(k, n, k_paper, n_paper=PAPER_N) -> dict:
    """Two-sided unconditional test (`barnard`) of k of n (here) against k_paper of n_paper (the paper)."""
    return {"here": int(k), "n": int(n), "paper": int(k_paper), "paper_n": int(n_paper),
            "p_value": barnard(k, n, k_paper, n_paper), "test": TEST}


def _one_sample(k_paper, rate, n_paper=PAPER_N) -> float:
    """Two-sided binomial test of the paper's count against a rate known far better than it."""
    from scipy.stats import binomtest

    return float(binomtest(int(k_paper), int(n_paper), min(max(rate, 1e-12), 1 - 1e-12)).pvalue)


def _object(name, height=None):
    if name == "cube":
        return Box(3.0)
    return Cone(1.0, height=height if height is not None else 3.0)


def _sample(obj, n, rng, sampling="area", band=0.0):
    """n triples (P, N, L) and the share of contacts kept; band > 0: contacts within band of the cone's
    rim or apex are rejected and drawn again (contacts are independent, so the kept ones are an
    independent sample of the surface without those bands)."""
    if band <= 0:
        return (*obj.sample_grasps(n, rng, surface_weights=sampling), 1.0)
    parts, got, drawn = [], 0, 0
    while got < 3 * n:
        m = max(1024, int(1.3 * (3 * n - got)) + 64)
        pts, nrm, lab = obj.sample(m, rng, surface_weights=sampling)
        r = np.hypot(pts[:, 0], pts[:, 1])
        near = (np.hypot(r - obj.radius, pts[:, 2]) < band) | (np.hypot(r, pts[:, 2] - obj.height) < band)
        keep = ~near
        parts.append((pts[keep], nrm[keep], lab[keep]))
        got += int(keep.sum())
        drawn += m
    pts, nrm, lab = (np.concatenate([q[j] for q in parts])[: 3 * n] for j in range(3))
    return pts.reshape(n, 3, 3), nrm.reshape(n, 3, 3), lab.reshape(n, 3), got / drawn


def _fc_rows(P, N, mu, count="fc", model="exact", turn=0.0, prefilter=True, codes=None):
    """(indices of the force-closure rows under one reading (see READINGS), hull UNKNOWN verdicts among
    the rows run).

    The pyramid readings run the hull oracle only on rows that can pass: an inscribed pyramid lies
    inside cone(mu), so only exact force-closure rows; a circumscribed one has its edges on
    cone(mu / cos(pi / m)), which is convex and so holds it. prefilter=False runs every row (tests).
    """
    codes = check_batch(P, N, mu) if codes is None else codes
    if model == "exact":
        ok = (codes == 2) | (codes == 1) if count == "fc+eq" else codes == 2
        return np.flatnonzero(ok), 0
    import oracles.hull as hull

    approx, edges = model.split("-")
    edges = int(edges)
    if not prefilter:
        rows = np.arange(len(P))
    elif approx == "inner":
        rows = np.flatnonzero(codes == 2)
    else:
        rows = np.flatnonzero(check_batch(P, N, mu / math.cos(math.pi / edges)) == 2)
    fc, unknown = [], 0
    for i in rows:
        v = int(hull.check(P[i], N[i], mu, edges=edges, approximation=approx, turn=turn).verdict)
        if v == 2:
            fc.append(int(i))
        unknown += v == -1
    return np.array(fc, dtype=int), unknown


def _fc_count(P, N, mu, count="fc", model="exact", **kw):
    """Force-closure grasps among P, N under one reading (see READINGS)."""
    return len(_fc_rows(P, N, mu, count, model, **kw)[0])


def big_rates(n=1_000_000, seed=0, chunk=200_000) -> dict:
    """{(experiment, angle): {"force_closure", "n", "rate", "ci95", "paper", "p_value", "p_two_sample",
    "seed"}} from n triples per row (seeded per row, chunked: memory bounded by the chunk).

    p_value: the one-sample binomial test of the paper's count out of 10,000 against the rate, which
    n = 10^6 triples know ten times better than the paper's sample (its interval is about a tenth as
    wide), so treating it as exact changes p little; p_two_sample: `compare` beside it.
    """
    out = {}
    for e_idx, key in enumerate(ORDER):
        name, angle = key
        obj = _object(name)
        mu = math.tan(math.radians(angle))
        rng = np.random.default_rng([seed, 1000 + e_idx])
        k = done = 0
        while done < n:
            m = min(chunk, n - done)
            P, N, _ = obj.sample_grasps(m, rng)
            k += _fc_count(P, N, mu)
            done += m
        rate = k / n
        out[key] = {"force_closure": k, "n": n, "rate": rate, "ci95": _interval(k, n), "paper": PUBLISHED[key],
                    "p_value": _one_sample(PUBLISHED[key], rate),
                    "p_two_sample": compare(k, n, PUBLISHED[key])["p_value"], "seed": [seed, 1000 + e_idx]}
    return out


def _half(reading, a):
    return a / 2 if READINGS[reading].angle == "full" else a


def scan(heights, n=100_000, seed=0, readings=None, angles=(10, 20), pyramid_n=None) -> dict:
    """The cone's force-closure count per PAPER_N against its height (radius 1).

    {reading: {angle: [{"height", "force_closure", "n", "per_10000", "ci95_per_10000", "unknown",
    "kept"}]}}. The same triples for both angles and for every reading of one sampling convention and
    band at one height (seeds [seed, 2000 + sampling, height index] and [seed, 2100 + band index,
    height index]), so the curves are comparable. The pyramid readings run the hull oracle (about 7 ms
    a grasp) on the first `pyramid_n` triples only (default n // 5). kept: share of contacts kept.
    """
    readings = list(READINGS) if readings is None else list(readings)
    pyramid_n = n // 5 if pyramid_n is None else pyramid_n
    bands = sorted({READINGS[r].band for r in readings if READINGS[r].band > 0})
    out = {r: {a: [] for a in angles} for r in readings}
    for h_idx, h in enumerate(heights):
        obj = Cone(1.0, height=float(h))
        samples, codes = {}, {}
        for r in readings:
            rd = READINGS[r]
            key = (rd.sampling, rd.band)
            if key not in samples:
                s = (2000 + ("area", "equal").index(rd.sampling) if rd.band == 0 else 2100 + bands.index(rd.band))
                samples[key] = _sample(obj, n, np.random.default_rng([seed, s, h_idx]), rd.sampling, rd.band)
            P, N, _, kept = samples[key]
            m = n if rd.model == "exact" else min(pyramid_n, n)
            for a in angles:
                mu = math.tan(math.radians(_half(r, a)))
                if (key, mu, m) not in codes:  # one check_batch per sample, angle and row count
                    codes[(key, mu, m)] = check_batch(P[:m], N[:m], mu)
                rows, unknown = _fc_rows(P[:m], N[:m], mu, rd.count, rd.model, codes=codes[(key, mu, m)])
                k = len(rows)
                lo, hi = _interval(k, m)
                out[r][a].append({"height": float(h), "force_closure": int(k), "n": int(m),
                                  "per_10000": PAPER_N * k / m, "ci95_per_10000": (PAPER_N * lo, PAPER_N * hi),
                                  "unknown": int(unknown), "kept": float(kept)})
    return out


def _edge(h0, o0, h1, o1):
    """The height between h0 (o0 < 0) and h1 (o1 >= 0) where the linearly interpolated o is 0."""
    return h0 + (h1 - h0) * (-o0) / (o1 - o0) if o1 != o0 else h1



def _reach(h, o, qs, hc, oc, last):
    """From the crossing (hc, oc), walk over the heights qs (one direction) to where the two bands
    part (overlap o < 0): (that height, interpolated, False), or (last, True) if they never do."""
    ph, po = hc, oc
    for q in qs:
        if h[q] == hc:
            continue
        if o[q] < 0:
            return _edge(h[q], o[q], ph, po), False
        ph, po = h[q], o[q]
    return last, True

def crossings(rows, k_paper, band) -> list:
    """Where a curve (scan rows of one reading and angle) crosses the published count.

    Each crossing height is interpolated linearly in log(count + 0.5) between grid points; its
    interval runs to where the curve's 95% band stops meeting the paper's (`band`, per 10,000),
    interpolated the same way between grid points; an end at the scanned range is marked open.
    Crossings whose intervals overlap are merged: [{"heights", "interval", "open"}].
    """
    h = [row["height"] for row in rows]
    g = [math.log(row["per_10000"] + 0.5) - math.log(k_paper + 0.5) for row in rows]
    o = [min(row["ci95_per_10000"][1] - band[0], band[1] - row["ci95_per_10000"][0]) for row in rows]
    found = []
    for i in range(len(h)):
        if g[i] == 0:
            found.append((h[i], i, i, o[i]))
        elif i + 1 < len(h) and g[i] * g[i + 1] < 0:
            t = g[i] / (g[i] - g[i + 1])
            found.append((h[i] + t * (h[i + 1] - h[i]), i, i + 1, o[i] + t * (o[i + 1] - o[i])))
    out = []
    at = min(k_paper - band[0], band[1] - k_paper)  # at a crossing the curve's band holds k_paper
    for hc, i, j, oc in found:
        oc = max(oc, at)
        lo, open_lo = _reach(h, o, range(i, -1, -1), hc, oc, h[0])
        hi, open_hi = _reach(h, o, range(j, len(h)), hc, oc, h[-1])
        open_ = [open_lo, open_hi]
        if out and lo <= out[-1]["interval"][1]:
            out[-1]["heights"].append(hc)
            out[-1]["interval"][1] = max(out[-1]["interval"][1], hi)
            out[-1]["open"][1] = open_[1]
        else:
            out.append({"heights": [hc], "interval": [lo, hi], "open": open_})
    return out


def fit(scanned, level=0.05) -> dict:
    """Per reading: for each angle, the p-value of the paper's count at every scanned height
    (`compare`: the scan's noise counts too), the heights with p > level, where the curve crosses the
    published count (`crossings`); and the height that fits both angles best.

    The joint fit at a height is the smaller of the two p-values; a reading "fits both" if some height
    has both above `level`. With the paper's 10,000 grasps that holds, roughly, for rates inside both
    of the paper's 95% intervals (`paper_interval`: about 23-46 and 189-248 per 10,000); both tests
    together are a test at a level of about 2 * level.
    """
    out = {}
    for r, by_angle in scanned.items():
        heights = [row["height"] for row in by_angle[10]]
        res = {"per_angle": {}, "joint": None}
        pvals = {}
        for a, rows in by_angle.items():
            k_paper = PUBLISHED[("cone", a)]
            ps = [compare(row["force_closure"], row["n"], k_paper)["p_value"] for row in rows]
            pvals[a] = ps
            res["per_angle"][a] = {
                "paper": k_paper, "paper_ci95": paper_interval(("cone", a)), "p_values": ps,
                "heights_consistent": [row["height"] for row, p in zip(rows, ps) if p > level],
                "crossings": crossings(rows, k_paper, paper_interval(("cone", a))),
                "closest_height": rows[int(np.argmax(ps))]["height"], "closest_p": float(max(ps))}
        joint = [min(pvals[10][i], pvals[20][i]) for i in range(len(heights))]
        best = int(np.argmax(joint))
        res["joint"] = {"height": heights[best], "p_10": pvals[10][best], "p_20": pvals[20][best],
                        "fits_both": bool(joint[best] > level),
                        "per_10000": {a: scanned[r][a][best]["per_10000"] for a in by_angle}}
        out[r] = res
    return out


def _turns(model):
    """Turns (degrees) of a pyramid's edges reported beside turn 0: a quarter and a half of the angle
    between edges (4 edges: 22.5 and 45)."""
    m = int(model.split("-")[1])
    return (90.0 / m, 180.0 / m)


def confirm_samples(reading, height, n=100_000, seed=1):
    """The fresh triples of `confirm`: seeded by reading and height ([seed, 3000, reading index,
    round(1000 height)]), so no two confirmations share a random stream."""
    rd = READINGS[reading]
    obj = Cone(1.0, height=float(height))
    return obj, _sample(obj, n, np.random.default_rng(_confirm_seed(reading, height, seed)), rd.sampling, rd.band)


def _confirm_seed(reading, height, seed):
    return [seed, 3000, list(READINGS).index(reading), int(round(1000 * height))]


def confirm(reading, height, n=100_000, seed=1, angles=(10, 20), turns=True) -> dict:
    """One reading at one height on `n` fresh triples (`confirm_samples`), every row through the hull
    oracle's pre-filter for the pyramid readings.

    {angle: {**compare(...), "per_10000", "classes", "unknown", "turns"}} and "holds": both p-values
    above 0.05 (a test that does not reject; not a proof). classes: the configuration classes
    (`reproduce.configuration`) of the force-closure grasps; turns (pyramids, turns=True): the
    count with the edges turned about each normal by `_turns` degrees, where turn 0 is consistent
    with at least one of the two counts (else None).
    """
    from closure.studies.reproduce import configuration

    rd = READINGS[reading]
    obj, (P, N, L, kept) = confirm_samples(reading, height, n, seed)
    cls = configuration(obj, L)
    out = {"reading": reading, "height": float(height), "n": n, "seed": _confirm_seed(reading, height, seed),
           "kept": kept}
    for a in angles:
        mu = math.tan(math.radians(_half(reading, a)))
        codes = check_batch(P, N, mu)
        rows, unknown = _fc_rows(P, N, mu, rd.count, rd.model, codes=codes)
        k = len(rows)
        out[a] = {**compare(k, n, PUBLISHED[("cone", a)]), "per_10000": PAPER_N * k / n,
                  "classes": dict(Counter(cls[i] for i in rows).most_common()), "unknown": int(unknown)}
        out[a]["turns"] = None
    # turns: only where turn 0 is consistent with a published count (far-off pyramids stay far off)
    for a in angles:
        if turns and rd.model != "exact" and max(out[b]["p_value"] for b in angles) > 0.05:
            mu = math.tan(math.radians(_half(reading, a)))
            codes = check_batch(P, N, mu)
            out[a]["turns"] = {}
            for t in _turns(rd.model):
                kt = _fc_count(P, N, mu, rd.count, rd.model, turn=math.radians(t), codes=codes)
                out[a]["turns"][f"{t:g}"] = {"force_closure": kt, "per_10000": PAPER_N * kt / n,
                                             "p_value": compare(kt, n, PUBLISHED[("cone", a)])["p_value"]}
    out["holds"] = all(out[a]["p_value"] > 0.05 for a in angles)
    return out


#: reading -> (line style, marker) in the figure; readings that coincide stay distinguishable
_STYLE = {"area": ("-", "o"), "equal": ("--", "s"), "apex-angle": (":", "v"), "equilibria-as-fc": ("-.", "^"),
          "pyramid-4": ("-", "D"), "pyramid-8": ("--", "P"), "pyramid-4-outer": (":", "X")}


def draw(scanned, readings=None, marks=()):
    """The figure of `figure` (matplotlib Figure); marks: [(reading, height, {angle: per_10000})] of the
    confirmed points."""
    from matplotlib.ticker import FixedLocator, NullFormatter, NullLocator, ScalarFormatter

    from closure.studies.plot import _plt

    plt = _plt()
    readings = list(scanned) if readings is None else readings
    angles = sorted(next(iter(scanned.values())))
    fig, axes = plt.subplots(1, len(angles), figsize=(6.2 * len(angles), 4.6))
    colors = plt.get_cmap("tab20").colors
    for ax, a in zip(np.atleast_1d(axes), angles):
        band = paper_interval(("cone", a))
        ax.axhspan(*band, color="0.85", zorder=0, label="paper's 95% interval")
        ax.axhline(PUBLISHED[("cone", a)], color="k", ls="--", lw=1, label="paper's count (33; 217)")
        for c, r in enumerate(readings):
            rows = scanned[r][a]
            h = [row["height"] for row in rows]
            y = [max(row["per_10000"], 0.5) for row in rows]
            lo = [max(row["ci95_per_10000"][0], 0.5) for row in rows]
            hi = [row["ci95_per_10000"][1] for row in rows]
            ls, mk = _STYLE.get(r, ("-", "."))
            (line,) = ax.plot(h, y, ls=ls, marker=mk, ms=3, lw=1.1, color=colors[(2 * c) % 20 + c // 10],
                              label=r)
            ax.fill_between(h, lo, hi, color=line.get_color(), alpha=0.12, lw=0)
        for r, hh, counts in marks:
            if a in counts:
                ax.plot([hh], [counts[a]], marker="*", ms=11, color="crimson", mec="k", zorder=5)
                ax.annotate(f"{r} at {hh:.3g}", (hh, counts[a]), textcoords="offset points", xytext=(4, 6),
                            fontsize=7, color="crimson")
        ax.axvline(3.0, color="0.5", ls=":", lw=1)
        ax.axvline(math.sqrt(99.0), color="0.5", ls="-.", lw=1)
        ax.set_yscale("log")
        ticks = [1, 2, 5, 10, 20, 50, 100, 200, 500, 1000]
        ax.yaxis.set_major_locator(FixedLocator(ticks))
        ax.yaxis.set_major_formatter(ScalarFormatter())
        ax.yaxis.set_minor_locator(NullLocator())
        ax.yaxis.set_minor_formatter(NullFormatter())
        ax.set_xlabel("cone height (base radius 1)")
        ax.set_ylabel("force-closure grasps per 10,000")
        ax.set_title(f"friction half-angle {a} degrees (paper: {PUBLISHED[('cone', a)]})", fontsize=10)
    np.atleast_1d(axes)[-1].legend(fontsize=6.5, loc="center left", bbox_to_anchor=(1.01, 0.5))
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    fig.text(0.01, 0.01, "dotted: height 3 (slant sqrt(10), the reproduction); dash-dot: height 9.95 (slant 10, "
             "the printed text); stars: fits retested on fresh triples and consistent there", fontsize=8)
    return fig


def figure(scanned, path, readings=None, marks=()):
    """Count per 10,000 against the cone's height, one panel per angle, a line per reading (95%
    intervals shaded), the published count and its 95% interval, heights 3 and 9.95 and the confirmed
    points marked. Returns the path."""
    from closure.studies.plot import save

    return save(draw(scanned, readings, marks), path)
