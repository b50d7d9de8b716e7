"""The published counts' study: 1e6-triple rates of the paper's rows and the cone's height scan.

Run from the repository root (about five minutes on two cores):

    python reports/make_paper_study.py

writes reports/paper-study.json and reports/figures/paper-cone-height-scan.png, which
reports/make_paper_md.py puts into reports/paper.md. Seeded: a rerun gives the same numbers.
"""

import json
from pathlib import Path

import numpy as np

from closure.studies import paper_counts as S

ROOT = Path(__file__).resolve().parent.parent
#: cone heights scanned (base radius 1): 3 is the reproduction's reading (slant sqrt(10)), sqrt(99) the literal
#: slant 10; the grid is finer where the counts change fastest
HEIGHTS = [0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0, 2.25, 2.5, 2.75, 3.0, 3.25, 3.5, 3.75, 4.0, 4.5, 5.0, 5.5,
           6.0, 7.0, 8.0, 9.0, float(np.sqrt(99.0)), 11.0, 12.0]
SCAN_N = 100_000
PYRAMID_N = 10_000
BIG_N = 1_000_000
#: a joint fit found by the scan is retested on this many fresh triples (seed 1)
CONFIRM_N = 100_000
SEED = 0


def main():
    big = S.big_rates(BIG_N, seed=SEED)
    scanned = S.scan(HEIGHTS, n=SCAN_N, seed=SEED, pyramid_n=PYRAMID_N)
    fitted = S.fit(scanned)
    confirmed = [S.confirm(r, f["joint"]["height"], n=CONFIRM_N, seed=1)
                 for r, f in fitted.items() if f["joint"]["fits_both"]]
    # the printed text's literal slant 10 is a reading fixed before looking at any count: every reading there
    literal = [S.confirm(r, float(np.sqrt(99.0)), n=CONFIRM_N, seed=1) for r in S.READINGS]
    fig = S.figure(scanned, ROOT / "reports" / "figures" / "paper-cone-height-scan.png")
    out = {"commands": ["python reports/make_paper_study.py"], "seed": SEED, "big_n": BIG_N, "scan_n": SCAN_N,
           "pyramid_n": PYRAMID_N, "heights": HEIGHTS,
           "big_rates": [{"experiment": e, "half_angle_degrees": a, **v} for (e, a), v in sorted(big.items())],
           "readings": {r: v[4] for r, v in S.READINGS.items()},
           "scan": {r: {str(a): rows for a, rows in by.items()} for r, by in scanned.items()},
           "fit": {r: {"per_angle": {str(a): x for a, x in f["per_angle"].items()},
                       "joint": {**f["joint"], "per_10000": {str(a): x for a, x in f["joint"]["per_10000"].items()}}}
                   for r, f in fitted.items()},
           "confirm_n": CONFIRM_N,
           "confirmed": [{**{k: v for k, v in c.items() if not isinstance(k, int)},
                          "angles": {str(a): c[a] for a in c if isinstance(a, int)}} for c in confirmed],
           "literal_slant_10": [{**{k: v for k, v in c.items() if not isinstance(k, int)},
                                 "angles": {str(a): c[a] for a in c if isinstance(a, int)}} for c in literal],
           "figure": str(Path(fig).relative_to(ROOT))}
    (ROOT / "reports" / "paper-study.json").write_text(json.dumps(out, indent=1) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
