"""The paper's published force-closure counts beside the reproduction, and a study of the cone's.

Section IV of the paper reports, out of 10,000 random three-finger grasps: cube of side 3 at a
friction half-angle of 10 degrees, 284 force-closure grasps; cone of base radius 1 at 10 degrees,
33; at 20 degrees, 217 (`PUBLISHED`).

* `compare(k, n, k_paper)`: the two-sided test of a reproduction against a published count, both
  binomial samples (Fisher's exact test on the 2 x 2 table; with 10,000 grasps on each side it
  and the unconditional tests agree to the digits shown).
* `big_rates(n)`: the force-closure rate of the three published rows from `n` triples (chunked).
* `scan(...)`: the cone's force-closure count per 10,000 against its height (radius 1) at both
  angles, under each reading in `READINGS`, and `fit(...)`: where each published count is
  reached, and the height, if any, that fits both together.

Counts are exact verdicts of `check_batch` (or of the hull oracle's pyramids for the linearised
readings, which are inexact by design and said so); every sample is seeded.
"""

from __future__ import annotations

import math

import numpy as np

from closure.batch.driver import check_batch
from closure.testing.objects import Box, Cone

__all__ = ["PUBLISHED", "PAPER_N", "READINGS", "compare", "big_rates", "scan", "fit", "confirm", "figure"]

#: (experiment, friction half-angle in degrees) -> force-closure grasps out of PAPER_N (Section IV)
PUBLISHED = {("cube", 10): 284, ("cone", 10): 33, ("cone", 20): 217}
PAPER_N = 10_000

#: the readings of the paper's set-up a 2003 implementation may plausibly have used:
#: name -> (surface sampling, how the angle is read, what is counted, cone model, meaning)
READINGS = {
    "area": ("area", "half", "fc", "exact", "uniform by area, the angle a half-angle (the reproduction's reading)"),
    "equal": ("equal", "half", "fc", "exact", "base or lateral surface with probability 1/2 each"),
    "apex-angle": ("area", "full", "fc", "exact", "the angle read as the full apex angle (half-angle 5 and 10)"),
    "equilibria-as-fc": ("area", "half", "fc+eq", "exact", "EQUILIBRIUM grasps counted as force closure"),
    "pyramid-4": ("area", "half", "fc", "inner-4", "friction cones linearised as inscribed 4-edge pyramids"),
    "pyramid-8": ("area", "half", "fc", "inner-8", "friction cones linearised as inscribed 8-edge pyramids"),
    "pyramid-4-outer": ("area", "half", "fc", "outer-4", "circumscribed 4-edge pyramids (a larger cone)"),
}


def _interval(k, n):
    from scipy.stats import binomtest

    ci = binomtest(int(k), int(n)).proportion_ci(confidence_level=0.95, method="exact")
    return float(ci.low), float(ci.high)


def compare(k, n, k_paper, n_paper=PAPER_N) -> dict:
    """Two-sided Fisher exact test of k of n (here) against k_paper of n_paper (the paper)."""
    from scipy.stats import fisher_exact

    _, p = fisher_exact([[int(k), int(n - k)], [int(k_paper), int(n_paper - k_paper)]], alternative="two-sided")
    return {"here": int(k), "n": int(n), "paper": int(k_paper), "paper_n": int(n_paper), "p_value": float(p),
            "test": "Fisher exact, two-sided"}


def _one_sample(k_paper, rate, n_paper=PAPER_N) -> float:
    """Two-sided binomial test of the paper's count against a rate known far better than it."""
    from scipy.stats import binomtest

    return float(binomtest(int(k_paper), int(n_paper), min(max(rate, 1e-12), 1 - 1e-12)).pvalue)


def _object(name, height=None):
    if name == "cube":
        return Box(3.0)
    return Cone(1.0, height=height if height is not None else 3.0)


def _fc_count(P, N, mu, count="fc", model="exact"):
    """Force-closure grasps among P, N under one reading (see READINGS)."""
    codes = check_batch(P, N, mu)
    if model == "exact":
        return int(np.sum(codes == 2)) + (int(np.sum(codes == 1)) if count == "fc+eq" else 0)
    import oracles.hull as hull

    approx, edges = model.split("-")
    edges = int(edges)
    if approx == "inner":  # an inscribed pyramid lies inside the cone: only force-closure rows can pass
        rows = np.flatnonzero(codes == 2)
    else:  # a circumscribed one lies inside the cone of friction mu / cos(pi / edges)
        rows = np.flatnonzero(check_batch(P, N, mu / math.cos(math.pi / edges)) == 2)
    return sum(int(hull.check(P[i], N[i], mu, edges=edges, approximation=approx).verdict) == 2 for i in rows)


def big_rates(n=1_000_000, seed=0, chunk=200_000) -> dict:
    """{(experiment, angle): {"force_closure", "n", "rate", "ci95", "paper", "p_value"}} from n triples
    per row (seeded, chunked: memory bounded by the chunk); p_value: the paper's count against the rate."""
    out = {}
    for e_idx, (name, angle) in enumerate(sorted(PUBLISHED)):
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
        out[(name, angle)] = {"force_closure": k, "n": n, "rate": rate, "ci95": _interval(k, n),
                              "paper": PUBLISHED[(name, angle)],
                              "p_value": _one_sample(PUBLISHED[(name, angle)], rate)}
    return out


def scan(heights, n=100_000, seed=0, readings=None, angles=(10, 20), pyramid_n=None) -> dict:
    """The cone's force-closure count per PAPER_N against its height (radius 1).

    {reading: {angle: [{"height", "force_closure", "n", "per_10000", "ci95_per_10000"}]}}. The same
    triples for both angles and for every reading of one sampling convention and height (seeds
    [seed, 2000 + sampling, height index]), so the curves are comparable. The pyramid readings run
    the hull oracle (about 7 ms a grasp) on the first `pyramid_n` triples only (default n // 5).
    """
    readings = list(READINGS) if readings is None else list(readings)
    pyramid_n = n // 5 if pyramid_n is None else pyramid_n
    out = {r: {a: [] for a in angles} for r in readings}
    for h_idx, h in enumerate(heights):
        obj = Cone(1.0, height=float(h))
        samples = {}
        for s_idx, sampling in enumerate(("area", "equal")):
            if any(READINGS[r][0] == sampling for r in readings):
                samples[sampling] = obj.sample_grasps(n, np.random.default_rng([seed, 2000 + s_idx, h_idx]),
                                                      surface_weights=sampling)
        for r in readings:
            sampling, angle_reading, count, model, _ = READINGS[r]
            P, N, _ = samples[sampling]
            m = n if model == "exact" else min(pyramid_n, n)
            for a in angles:
                half = a / 2 if angle_reading == "full" else a
                k = _fc_count(P[:m], N[:m], math.tan(math.radians(half)), count, model)
                lo, hi = _interval(k, m)
                out[r][a].append({"height": float(h), "force_closure": int(k), "n": int(m),
                                  "per_10000": PAPER_N * k / m, "ci95_per_10000": (PAPER_N * lo, PAPER_N * hi)})
    return out


def fit(scanned) -> dict:
    """Per reading: for each angle, the heights whose interval holds the published count (and whether
    the paper's count is consistent with the rate there); and the height that fits both angles best.

    The joint fit at a height is the smaller of the two two-sided p-values (`compare`) of the paper's
    counts (33 at 10 degrees, 217 at 20) against the counts measured there; a reading fits both only
    if some height has both p-values above 0.05.
    """
    out = {}
    for r, by_angle in scanned.items():
        heights = [row["height"] for row in by_angle[10]]
        res = {"per_angle": {}, "joint": None}
        pvals = {}
        for a, rows in by_angle.items():
            k_paper = PUBLISHED[("cone", a)]
            # both are samples: Fisher's test takes the scan's own noise into account too
            ps = [compare(row["force_closure"], row["n"], k_paper)["p_value"] for row in rows]
            pvals[a] = ps
            res["per_angle"][a] = {
                "paper": k_paper,
                "heights_consistent": [row["height"] for row, p in zip(rows, ps) if p > 0.05],
                "closest_height": rows[int(np.argmax(ps))]["height"], "closest_p": float(max(ps))}
        joint = [min(pvals[10][i], pvals[20][i]) for i in range(len(heights))]
        best = int(np.argmax(joint))
        res["joint"] = {"height": heights[best], "p_10": pvals[10][best], "p_20": pvals[20][best],
                        "fits_both": bool(joint[best] > 0.05),
                        "per_10000": {a: scanned[r][a][best]["per_10000"] for a in by_angle}}
        out[r] = res
    return out


def confirm(reading, height, n=100_000, seed=1, angles=(10, 20)) -> dict:
    """A fresh sample at one height: does a reading's joint fit hold up?

    A scan tests many heights and readings, so some fit at p > 0.05 by chance; a fit found there is
    retested here on `n` new triples (seed [seed, 3000]), all of them through the hull oracle for
    the pyramid readings. {angle: compare(...)} and "holds": both p-values above 0.05.
    """
    sampling, angle_reading, count, model, _ = READINGS[reading]
    P, N, _ = Cone(1.0, height=float(height)).sample_grasps(n, np.random.default_rng([seed, 3000]),
                                                            surface_weights=sampling)
    out = {"reading": reading, "height": float(height), "n": n, "seed": seed}
    for a in angles:
        half = a / 2 if angle_reading == "full" else a
        k = _fc_count(P, N, math.tan(math.radians(half)), count, model)
        out[a] = {**compare(k, n, PUBLISHED[("cone", a)]), "per_10000": PAPER_N * k / n}
    out["holds"] = all(out[a]["p_value"] > 0.05 for a in angles)
    return out


def figure(scanned, path, readings=None):
    """Count per 10,000 against the cone's height, one panel per angle, a line per reading, the
    published count marked; 95% intervals shaded. Returns the path."""
    from closure.studies.plot import _plt, save

    plt = _plt()
    readings = list(scanned) if readings is None else readings
    angles = sorted(next(iter(scanned.values())))
    fig, axes = plt.subplots(1, len(angles), figsize=(5.2 * len(angles), 3.8))
    for ax, a in zip(np.atleast_1d(axes), angles):
        for r in readings:
            rows = scanned[r][a]
            h = [row["height"] for row in rows]
            y = [row["per_10000"] for row in rows]
            lo = [row["ci95_per_10000"][0] for row in rows]
            hi = [row["ci95_per_10000"][1] for row in rows]
            (line,) = ax.plot(h, y, marker=".", lw=1.2, label=r)
            ax.fill_between(h, lo, hi, color=line.get_color(), alpha=0.15, lw=0)
        ax.axhline(PUBLISHED[("cone", a)], color="k", ls="--", lw=1)
        ax.text(ax.get_xlim()[0], PUBLISHED[("cone", a)], f" paper: {PUBLISHED[('cone', a)]}", va="bottom",
                fontsize=8)
        ax.axvline(3.0, color="0.6", ls=":", lw=1)
        ax.set_yscale("log")
        ax.set_xlabel("cone height (base radius 1); dotted: height 3 (slant sqrt(10))")
        ax.set_ylabel("force-closure grasps per 10,000")
        ax.set_title(f"friction angle {a} degrees", fontsize=10)
    np.atleast_1d(axes)[-1].legend(fontsize=7, loc="best")
    fig.tight_layout()
    return save(fig, path)
