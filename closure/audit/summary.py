"""Counting an audit as it goes: verdicts, the claimed x certified table, the miscalled rows
(docs/design.md, section "Auditing"); and summary.md and the table's PNG."""

from __future__ import annotations

import numpy as np

from closure.audit.claims import FC, LABELS, NONE, NOT_FC, claimed_fc, claimed_not_fc

__all__ = ["Tally", "CERTIFIED", "CLAIMED", "MISCALLS", "markdown", "plot"]

INVALID = -2
#: the certified axis of the table, in this order (INVALID: the row is not a valid grasp)
CERTIFIED = ((2, "FORCE_CLOSURE"), (1, "EQUILIBRIUM"), (0, "NO_EQUILIBRIUM"), (INVALID, "INVALID"))
#: the claimed axis, in this order (only the labels some row has are shown)
CLAIMED = (2, 1, 0, -1, FC, NOT_FC, NONE)
#: the kinds of miscall: claimed force closure but not; claimed not but it is; the equilibria claimed
#: force closure (a subset of the first, the classic error); a wrong verdict with FC not at stake
MISCALLS = {
    "false_force_closure": "claimed force closure, certified not force closure",
    "missed_force_closure": "claimed not force closure, certified force closure",
    "equilibrium_claimed_force_closure": "certified EQUILIBRIUM (marginal or rank deficient), claimed force closure",
    "wrong_verdict": "claimed EQUILIBRIUM or NO_EQUILIBRIUM, certified the other",
}


def miscall_masks(claims, verdicts) -> dict:
    """{kind: bool mask} of the rows each kind of miscall holds, and "all" (their union). Rows
    without claims (claims None) have none."""
    if claims is None:
        none = np.zeros(len(verdicts), dtype=bool)
        return {k: none for k in list(MISCALLS) + ["all"]}
    valid = verdicts >= 0
    fc = verdicts == 2
    out = {
        "false_force_closure": claimed_fc(claims) & valid & ~fc,
        "missed_force_closure": claimed_not_fc(claims) & fc,
        "equilibrium_claimed_force_closure": claimed_fc(claims) & (verdicts == 1),
        "wrong_verdict": ((claims == 0) | (claims == 1)) & ((verdicts == 0) | (verdicts == 1)) & (claims != verdicts),
    }
    out["all"] = out["false_force_closure"] | out["missed_force_closure"] | out["wrong_verdict"]
    return out


class Tally:
    """Counts over the chunks seen so far; memory grows only with the miscalled rows."""

    def __init__(self, claim_field=None, threshold=None):
        self.rows = 0
        self.filter_decided = 0
        self.table = {}  # (claim code, verdict code) -> count
        self.miscalled = {k: ([], []) for k in list(MISCALLS) + ["all"]}
        self.claim_field, self.threshold = claim_field, threshold
        self.has_ids = False

    def add(self, start, claims, verdicts, decided, ids, masks=None) -> np.ndarray:
        """Count one chunk (claims None: it has none); returns its mask of miscalled rows. `masks`:
        miscall_masks(claims, verdicts) if the caller has them already."""
        n = len(verdicts)
        self.rows += n
        self.has_ids |= ids is not None
        self.filter_decided += int(np.count_nonzero(decided))
        if claims is None:  # one bincount of the verdicts: every row is (no claim, verdict)
            counts = np.bincount(verdicts.astype(np.int64) + 2, minlength=5)
            for v in np.flatnonzero(counts).tolist():
                key = (NONE, v - 2)
                self.table[key] = self.table.get(key, 0) + int(counts[v])
            return np.zeros(n, dtype=bool)
        # one bincount over (claim, verdict) pairs: claims -9 .. 11, verdicts -2 .. 2
        pair = (claims.astype(np.int64) + 9) * 5 + (verdicts.astype(np.int64) + 2)
        counts = np.bincount(pair, minlength=21 * 5)
        for p in np.flatnonzero(counts).tolist():
            c, v = p // 5 - 9, p % 5 - 2
            self.table[(c, v)] = self.table.get((c, v), 0) + int(counts[p])
        if masks is None:
            masks = miscall_masks(claims, verdicts)
        for kind, mask in masks.items():
            local = np.flatnonzero(mask)
            rows, idl = self.miscalled[kind]
            rows.extend((local + start).tolist())
            idl.extend((local + start).tolist() if ids is None else [ids[i] for i in local.tolist()])
        return masks["all"]

    def to_dict(self, complete=True) -> dict:
        counts = {name: sum(k for (c, v), k in self.table.items() if v == code) for code, name in CERTIFIED}
        present = [c for c in CLAIMED if any(cc == c for cc, _ in self.table)]
        matrix = [[self.table.get((c, v), 0) for v, _ in CERTIFIED] for c in present]
        with_claim = sum(k for (c, _), k in self.table.items() if c != NONE)
        valid = self.rows - counts["INVALID"]
        mis = {}
        for kind, (rows, idl) in self.miscalled.items():
            # ids: null when the rows have none (the row numbers are the ids)
            mis[kind] = {"count": len(rows), "rows": list(rows), "ids": list(idl) if self.has_ids else None}
            if kind in MISCALLS:
                mis[kind]["meaning"] = MISCALLS[kind]
        return {
            "rows": self.rows,
            "complete": complete,
            "counts": counts,
            "filter_decided": self.filter_decided,
            "exact_path": valid - self.filter_decided,
            "claims": {"field": self.claim_field, "threshold": self.threshold, "rows_with_claim": with_claim},
            "confusion": {"claimed": [LABELS[c] for c in present], "certified": [n for _, n in CERTIFIED],
                          "counts": matrix},
            "miscalled": mis,
        }


def _ids(ids, limit=20):
    shown = ", ".join(str(i) for i in ids[:limit])
    return shown + (f", ... ({len(ids) - limit} more; all in summary.json)" if len(ids) > limit else "")


def markdown(s: dict) -> str:
    """summary.md from summary.json's dictionary."""
    out = [f"# closure audit: {s.get('source', 'grasps')}", ""]
    if not s["complete"]:
        out += [f"**Interrupted**: the first {s['rows']} rows were audited; the files hold exactly those.", ""]
    c = s["counts"]
    out += [f"{s['rows']} grasps: " + ", ".join(f"{v} {k}" for k, v in c.items()) + "; "
            f"{s['filter_decided']} decided by the float filter, {s['exact_path']} by the exact path. "
            "Every verdict is exact for the floats in the file (docs/design.md).", ""]
    conf = s["confusion"]
    cl = s["claims"]
    if cl["rows_with_claim"]:
        how = f"scores above {cl['threshold']} count as claimed force closure" if cl["threshold"] is not None \
            else "bools, verdict names or codes"
        out += [f"## Claimed ({cl['field']}: {how}) x certified", "",
                "| claimed \\ certified | " + " | ".join(conf["certified"]) + " |",
                "|---|" + "---:|" * len(conf["certified"])]
        out += [f"| {name} | " + " | ".join(str(x) for x in row) + " |"
                for name, row in zip(conf["claimed"], conf["counts"])]
        out += [""]
        out += ["## Miscalled", ""]
        for kind, meaning in MISCALLS.items():
            m = s["miscalled"][kind]
            shown = m["ids"] if m["ids"] is not None else m["rows"]
            out += [f"* {meaning}: **{m['count']}**" + (f" (ids: {_ids(shown)})" if m["count"] else "")]
        out += ["", f"{s['miscalled']['all']['count']} rows miscalled in all."]
    else:
        out += ["No claims in the file: verdicts only."]
    if s.get("cases") is not None:
        out += ["", f"Case files (`closure replay DIR/cases/*.json` re-checks them): {s['cases_written']} "
                f"under cases/ (at most {s['max_cases']}, one per distinct grasp)."]
    if s.get("invalid"):
        out += ["", f"{s['invalid']} rows are not valid grasps: invalid.jsonl gives each row's reason."]
    if s.get("plot_note"):
        out += ["", s["plot_note"]]
    return "\n".join(out) + "\n"


def plot(s: dict, path):
    """The confusion table as a PNG at `path` (`closure.audit.png`: numpy and zlib, no matplotlib);
    returns None (a note instead if there were one to give)."""
    from closure.audit.png import table_png
    from closure.testing.fuzz.files import write_atomic

    conf = s["confusion"]
    write_atomic(path, table_png(conf["claimed"], conf["certified"], conf["counts"]))
    return None
