"""The published counts' study: 1e6-triple rates of the paper's rows and the cone's height scan.

Run from the repository root (about 15 minutes on two shared cores: the scan's hull-oracle pyramids
and the fresh-sample confirmations, with their pyramid turns, take most of it):

    python reports/make_paper_study.py

writes reports/paper-study.json and reports/figures/paper-cone-height-scan.png, which
reports/make_paper_md.py puts into reports/paper.md. Seeded: a rerun gives the same numbers.
"""

import json
import os
import sys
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
#: a joint fit found by the scan is retested on this many fresh triples (seed 1, and the reading and height)
CONFIRM_N = 100_000
SEED = 0
#: the paper's height, where every reading is also run on fresh triples (the rim/apex bands are readings of
#: the paper's own cone)
PAPER_HEIGHT = 3.0


def _confirmed(c):
    return {**{k: v for k, v in c.items() if not isinstance(k, int)},
            "angles": {str(a): c[a] for a in c if isinstance(a, int)}}


def _log(msg):
    if os.environ.get("PAPER_STUDY_QUIET") is None:
        print(msg, file=sys.stderr, flush=True)


def main(heights=HEIGHTS, scan_n=SCAN_N, pyramid_n=PYRAMID_N, big_n=BIG_N, confirm_n=CONFIRM_N, out_dir=ROOT):
    big = S.big_rates(big_n, seed=SEED)
    _log("big rates done")
    scanned = S.scan(heights, n=scan_n, seed=SEED, pyramid_n=pyramid_n)
    _log("scan done")
    fitted = S.fit(scanned)
    _log("fit done")
    confirmed = [S.confirm(r, f["joint"]["height"], n=confirm_n, seed=1)
                 for r, f in fitted.items() if f["joint"]["fits_both"]]
    _log("confirmations done")
    # the printed text's literal slant 10 is a reading fixed before looking at any count: every reading there
    literal = [S.confirm(r, float(np.sqrt(99.0)), n=confirm_n, seed=1) for r in S.READINGS]
    _log("literal slant 10 done")
    at3 = [S.confirm(r, PAPER_HEIGHT, n=confirm_n, seed=1, turns=False) for r in S.READINGS
           if S.READINGS[r].band > 0]
    marks = [(c["reading"], c["height"], {a: c[a]["per_10000"] for a in (10, 20)})
             for c in confirmed + literal if c["holds"]]
    fig = S.figure(scanned, Path(out_dir) / "reports" / "figures" / "paper-cone-height-scan.png", marks=marks)
    out = {"commands": ["python reports/make_paper_study.py"], "seed": SEED, "big_n": big_n, "scan_n": scan_n,
           "pyramid_n": pyramid_n, "heights": list(heights), "test": S.TEST,
           "paper_ci95": {str(a): S.paper_interval(("cone", a)) for a in (10, 20)},
           "big_rates": [{"experiment": e, "half_angle_degrees": a, **big[(e, a)]} for e, a in S.ORDER],
           "readings": {r: v.meaning for r, v in S.READINGS.items()},
           "scan": {r: {str(a): rows for a, rows in by.items()} for r, by in scanned.items()},
           "fit": {r: {"per_angle": {str(a): x for a, x in f["per_angle"].items()},
                       "joint": {**f["joint"], "per_10000": {str(a): x for a, x in f["joint"]["per_10000"].items()}}}
                   for r, f in fitted.items()},
           "confirm_n": confirm_n,
           "confirmed": [_confirmed(c) for c in confirmed],
           "literal_slant_10": [_confirmed(c) for c in literal],
           "paper_height": PAPER_HEIGHT,
           "rim_apex_at_paper_height": [_confirmed(c) for c in at3],
           "figure": str(Path(fig).relative_to(out_dir))}
    (Path(out_dir) / "reports" / "paper-study.json").write_text(json.dumps(out, indent=1) + "\n", encoding="utf-8")
    return out


if __name__ == "__main__":
    main()
