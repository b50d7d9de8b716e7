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

    #: rows of (score, verdict) the figure's score panel draws at most: a uniform sample (reservoir
    #: sampling, seeded) keeps memory bounded whatever N is
    SAMPLE = 20_000

    def sample_scores(self, scores, verdicts) -> None:
        """Add one chunk's quality scores (None: no scores) to the bounded sample."""
        if scores is None:
            return
        if not hasattr(self, "_sc"):
            self._sc, self._sv, self._seen = np.empty(0), np.empty(0, dtype=np.int8), 0
            self._rng = np.random.default_rng(0)
        k = self.SAMPLE - len(self._sc)
        if k > 0:  # fill up first
            self._sc = np.r_[self._sc, scores[:k]]
            self._sv = np.r_[self._sv, verdicts[:k]]
            self._seen += min(k, len(scores))
            scores, verdicts = scores[k:], verdicts[k:]
        if len(scores):  # row t (0-based, t >= SAMPLE) replaces a random slot with probability SAMPLE / (t + 1)
            t = self._seen + np.arange(len(scores))
            j = self._rng.integers(0, t + 1)
            keep = j < self.SAMPLE
            self._sc[j[keep]] = scores[keep]
            self._sv[j[keep]] = verdicts[keep]
            self._seen += len(scores)

    def score_sample(self):
        """{"score", "verdict"} arrays of the sample, or None when the claims were not scores."""
        return {"score": self._sc, "verdict": self._sv} if hasattr(self, "_sc") else None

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


#: short labels for the figure's axes (the table in summary.md spells them out)
_SHORT = {"FORCE_CLOSURE": "FC", "EQUILIBRIUM": "EQ", "NO_EQUILIBRIUM": "NO_EQ", "INVALID": "INVALID",
          "UNKNOWN": "UNKNOWN", "FC": "FC", "not FC": "not FC", "none": "none"}


def _is_miscall(claim, certified):
    """Is a cell of the table (claimed label, certified label) a miscall? (the kinds in MISCALLS)"""
    fc_claim = claim in ("FORCE_CLOSURE", "FC")
    if certified == "INVALID":
        return False
    if fc_claim:
        return certified != "FORCE_CLOSURE"
    if claim in ("not FC", "EQUILIBRIUM", "NO_EQUILIBRIUM"):
        return certified == "FORCE_CLOSURE" or (claim != "not FC" and certified != claim)
    return False


def plot(s: dict, path, sample=None):
    """The audit's figure as a PNG at `path`; None, or a note if matplotlib is missing.

    Left: the claimed x certified table (shade ~ log(1 + count); miscalled cells outlined in red).
    Right, where the miscalls lie: with quality scores (`sample`: {"score", "verdict"} arrays of a
    bounded sample of rows), the score's distribution per certified verdict beside the threshold;
    otherwise the miscalled rows' positions in the file, by kind; without claims, the verdict counts.
    """
    from closure.errors import MissingExtra, import_extra

    try:
        matplotlib = import_extra("matplotlib", "the audit's confusion-table PNG")
    except MissingExtra as exc:
        return f"No confusion.png: {exc}."
    matplotlib.use("Agg")
    import io

    import matplotlib.pyplot as plt

    from closure.testing.fuzz.files import write_atomic

    conf = s["confusion"]
    A = np.array(conf["counts"], dtype=float).reshape(len(conf["claimed"]), len(conf["certified"]))
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(9.6, 3.4), gridspec_kw={"width_ratios": [1, 1.25]})
    ax.imshow(np.log1p(A) if A.size else np.zeros((1, 4)), cmap="Blues", vmin=0, aspect="auto")
    ax.set_xticks(range(len(conf["certified"])), [_SHORT.get(c, c) for c in conf["certified"]], fontsize=8)
    ax.set_yticks(range(len(conf["claimed"])), [_SHORT.get(c, c) for c in conf["claimed"]], fontsize=8)
    top = np.log1p(A.max()) if A.size else 1.0
    for i in range(A.shape[0]):
        for j in range(A.shape[1]):
            dark = A.size and np.log1p(A[i, j]) > 0.6 * top
            ax.text(j, i, f"{int(A[i, j]):,}", ha="center", va="center", fontsize=8,
                    color="white" if dark else "black")
            if A[i, j] and _is_miscall(conf["claimed"][i], conf["certified"][j]):
                ax.add_patch(plt.Rectangle((j - 0.45, i - 0.45), 0.9, 0.9, fill=False, ec="crimson", lw=2))
    ax.set_xlabel("certified", fontsize=9)
    ax.set_ylabel("claimed", fontsize=9)
    ax.set_title("claimed x certified (red: miscalled)", fontsize=9)
    _where(bx, s, sample)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    plt.close(fig)
    write_atomic(path, buf.getvalue())
    return None


def _where(bx, s, sample):
    colours = {"FORCE_CLOSURE": "tab:green", "EQUILIBRIUM": "tab:orange", "NO_EQUILIBRIUM": "tab:grey"}
    mis = s["miscalled"]
    th = s["claims"]["threshold"]
    if sample is not None and th is not None and len(sample["score"]):
        sc, v = np.asarray(sample["score"], dtype=float), np.asarray(sample["verdict"])
        ok = np.isfinite(sc)
        lo, hi = (float(np.min(sc[ok])), float(np.max(sc[ok]))) if ok.any() else (0.0, 1.0)
        bins = np.linspace(lo, hi if hi > lo else lo + 1.0, 41)
        for code, name in ((2, "FORCE_CLOSURE"), (1, "EQUILIBRIUM"), (0, "NO_EQUILIBRIUM")):
            x = sc[ok & (v == code)]
            if len(x):
                bx.hist(x, bins=bins, histtype="step", lw=1.4, color=colours[name],
                        label=f"{_SHORT[name]} ({len(x):,})")
        bx.axvline(th, color="crimson", ls="--", lw=1)
        bx.set_yscale("log")
        bx.set_xlabel(f"claimed score ({s['claims']['field']}); dashed: threshold {th:g}", fontsize=9)
        bx.set_ylabel("rows" + (f" (a sample of {len(sc):,})" if len(sc) < s["rows"] else ""), fontsize=9)
        bx.set_title("scores by certified verdict: FC left of the line or EQ / NO_EQ right of it "
                     "are miscalled", fontsize=8)
        bx.legend(fontsize=7)
    elif mis["all"]["count"]:
        n = max(s["rows"], 1)
        bins = np.linspace(0, n, min(50, n) + 1)
        for kind, label, colour in (("equilibrium_claimed_force_closure", "EQ claimed FC", "tab:orange"),
                                    ("missed_force_closure", "FC claimed not FC", "tab:green"),
                                    ("wrong_verdict", "EQ / NO_EQ swapped", "tab:purple")):
            rows = mis[kind]["rows"]
            if rows:
                bx.hist(rows, bins=bins, histtype="step", lw=1.4, color=colour, label=f"{label} ({len(rows):,})")
        other = sorted(set(mis["false_force_closure"]["rows"]) - set(mis["equilibrium_claimed_force_closure"]["rows"]))
        if other:
            bx.hist(other, bins=bins, histtype="step", lw=1.4, color="crimson",
                    label=f"NO_EQ claimed FC ({len(other):,})")
        bx.set_xlabel("row in the file", fontsize=9)
        bx.set_ylabel("miscalled rows per bin", fontsize=9)
        bx.set_title("where the miscalled rows lie in the file", fontsize=9)
        bx.legend(fontsize=7)
    else:
        names = [n for n in ("FORCE_CLOSURE", "EQUILIBRIUM", "NO_EQUILIBRIUM", "INVALID")]
        bx.bar([_SHORT[n] for n in names], [s["counts"][n] for n in names], color="tab:blue")
        bx.set_yscale("log")
        bx.set_title("certified verdicts" + ("" if s["claims"]["rows_with_claim"] else " (no claims in the file)"),
                     fontsize=9)
    bx.tick_params(labelsize=8)
