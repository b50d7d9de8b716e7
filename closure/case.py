"""Case files: a grasp, how it arose, and every method's verdict (design section 7).

JSON with ``"format": "closure-case/1"``. Inputs are written as float.hex
strings so they round-trip bit for bit; the id is a hash of the inputs.
`replay` re-runs the recorded methods and reports any verdict that changed.
"""

from __future__ import annotations

import hashlib
import json
import platform
from pathlib import Path

import numpy as np

from .api import check
from .contact import as_grasp
from .verdict import InvalidGrasp

__all__ = ["make_case", "load_case", "replay", "FORMAT"]

FORMAT = "closure-case/1"
METHODS = ("exact", "paper")


def _hex(a) -> list:
    return [[float(x).hex() for x in row] for row in a]


def case_id(grasp) -> str:
    canon = json.dumps({"points": _hex(grasp.points), "normals": _hex(grasp.normals),
                        "mu": [float(x).hex() for x in grasp.mu]}, sort_keys=True)
    return hashlib.sha256(canon.encode()).hexdigest()[:16]


def versions() -> dict:
    import scipy

    from . import __version__

    return {"closure": __version__, "python": platform.python_version(), "numpy": np.__version__,
            "scipy": scipy.__version__}


def make_case(points, normals, mu, *, methods=METHODS, generator=None, note=None) -> dict:
    grasp = as_grasp(points, normals, mu)
    results = {}
    for m in methods:
        r = check(grasp.points, grasp.normals, grasp.mu, method=m)
        results[m] = {"verdict": r.verdict.name, "certified": r.certified, "details": r.details}
    return {
        "format": FORMAT,
        "id": case_id(grasp),
        "inputs": {"points": _hex(grasp.points), "normals": _hex(grasp.normals),
                   "mu": [float(x).hex() for x in grasp.mu]},
        "generator": generator or {"family": "hand-made", "seed": None, "index": None},
        "note": note,
        "results": results,
        "versions": versions(),
    }


def load_case(path) -> dict:
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise InvalidGrasp(f"case file {path}: cannot read it ({exc})") from None
    except json.JSONDecodeError as exc:
        raise InvalidGrasp(f"case file {path}: not valid JSON ({exc.msg}, line {exc.lineno})") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise InvalidGrasp(f"case file {path}: format is not {FORMAT!r}")
    return data


def inputs(case: dict):
    try:
        raw = case["inputs"]
        pts = [[float.fromhex(x) for x in row] for row in raw["points"]]
        nrm = [[float.fromhex(x) for x in row] for row in raw["normals"]]
        mu = [float.fromhex(x) for x in raw["mu"]]
    except (KeyError, TypeError, ValueError) as exc:
        raise InvalidGrasp(f"case {case.get('id')}: bad inputs ({exc})") from None
    return pts, nrm, mu


def replay(case: dict) -> dict:
    """{method: (recorded, now)} for every recorded method whose verdict changed.

    Methods are those of the harness (`closure.harness`: check, paper, the
    oracles, plug-ins as module:function); "exact" is the older name of check.
    """
    from .harness import run_method

    pts, nrm, mu = inputs(case)
    results = case.get("results")
    if not isinstance(results, dict) or not results:
        raise InvalidGrasp(f"case {case.get('id')}: no recorded results to replay")
    changed = {}
    for m, rec in results.items():
        name = "check" if m == "exact" else m
        now = run_method(name, np.array(pts), np.array(nrm), np.array(mu))[0]
        if now != rec.get("verdict"):
            changed[m] = (rec.get("verdict"), now)
    return changed
