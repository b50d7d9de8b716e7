"""Copy the shrunk cases of the committed campaigns into reports/cases/ (the regression corpus).

Run from the repository root after the campaigns of reports/campaigns/README.md:

    python reports/collect_cases.py

Each copy keeps the methods whose verdicts are exact or deterministic in floats
(check, paper, plain-float, batch-numpy) and the method that disagreed, so the
corpus replays the finding itself without depending on solver versions for
the other oracles. Cases already in reports/cases/ with the same id are
overwritten (the same inputs give the same file up to versions).
"""

import json
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
KEEP = ("check", "paper", "plain-float", "batch-numpy")


def main():
    dst = ROOT / "reports" / "cases"
    n = 0
    for campaign in sorted((ROOT / "reports" / "campaigns").iterdir()):
        src = campaign / "cases"
        if not src.is_dir():
            continue
        for path in sorted(src.glob("*.json")):
            case = json.loads(path.read_text())
            method = (case.get("signature") or "").split(":")[0]
            case["results"] = {m: r for m, r in case["results"].items() if m in KEEP or m == method}
            case["note"] = (f"found by the campaign reports/campaigns/{campaign.name}: {case.get('signature')}; "
                            "shrunk; the corpus keeps the exact methods and the one that disagreed")
            (dst / f"campaign-{case['id']}.json").write_text(json.dumps(case, indent=1) + "\n")
            n += 1
    print(f"{n} cases copied into reports/cases/")


if __name__ == "__main__":
    main()
