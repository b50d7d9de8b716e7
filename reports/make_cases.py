"""Regenerate reports/cases/ from the hand-made known answers.

Run from the repository root:  python reports/make_cases.py

Writes one case file (closure-case/1) per case of tests/cases_known.py on
which the paper's literal procedure answers differently from the certified
verdict. Rerunning gives the same files up to the recorded versions and
filter counts.
"""

import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from cases_known import CASES  # noqa: E402

from closure.testing.case import make_case  # noqa: E402


def main() -> None:
    out = ROOT / "reports" / "cases"
    out.mkdir(parents=True, exist_ok=True)
    for name, p, n, mu, expected, paper, reason in CASES:
        if paper is None:
            continue
        case = make_case(p, n, mu, generator={"family": "hand-made", "seed": None, "index": None, "name": name},
                         note="the paper's literal procedure differs from the certified verdict: " + reason)
        assert case["results"]["exact"]["verdict"] == expected.name
        (out / f"{name}.json").write_text(json.dumps(case, indent=1) + "\n", encoding="utf-8")
        print(f"{name}: exact {expected.name}, paper {paper.name}")


if __name__ == "__main__":
    main()
