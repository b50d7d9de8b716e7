"""Case files of miscalled grasps (closure-case/1, the format `closure replay` reads; written as
`closure.testing.fuzz.write_case` writes them, with the one method ``check``).

Unlike a campaign's write_case, this runs ``check`` once per case (its verdict is also the
``truth``) and reads the installed versions once per audit: an audit writes up to --max-cases
files and each costs one certified check.
"""

from __future__ import annotations

import json
import math
import os

import numpy as np

from closure.audit.claims import LABELS

__all__ = ["CaseWriter"]

NAMES = {2: "FORCE_CLOSURE", 1: "EQUILIBRIUM", 0: "NO_EQUILIBRIUM", -2: "INVALID"}


class CaseWriter:
    """Writes one case file per distinct grasp under `directory`, at most `max_cases`."""

    def __init__(self, directory, source, max_cases):
        self.directory, self.source, self.max_cases = directory, source, max_cases
        self.by_bytes = {}  # the row's bytes -> its case file (a cheap key: no validation, no hash of hex)
        self.cids = set()
        self._versions = None

    def rows(self, ch, v, mis, row_arrays):
        """[{row, id, case}] for the miscalled rows of a chunk that have (or now get) a case file."""
        out = []
        if not mis.any() or len(self.cids) >= self.max_cases:
            # past the cap no row gets a file, and rows repeating a written grasp are no longer looked
            # up (hashing every miscalled row of millions costs more than the audit): every miscalled
            # row is still in summary.json's miscalled lists
            return out
        for k in np.flatnonzero(mis).tolist():
            arrays = row_arrays(ch, k)
            if arrays is None:  # pragma: no cover (a miscalled row has a verdict, so it was read)
                continue
            key = b"".join(np.ascontiguousarray(a, dtype=np.float64).tobytes() for a in arrays)
            row, ident = ch.start + k, ch.start + k if ch.ids is None else ch.ids[k]
            if key not in self.by_bytes:
                if len(self.cids) >= self.max_cases:
                    continue
                note = (f"closure audit of {self.source}: row {row} (id {ident}) claimed "
                        f"{LABELS[int(ch.claims[k])]}, certified {NAMES[int(v[k])]}")
                self.by_bytes[key] = self.write(*arrays, {"family": "audit", "source": self.source, "row": row,
                                                           "id": ident}, note)
            out.append({"row": row, "id": ident, "case": self.by_bytes[key]})
        return out

    def write(self, P, N, M, generator, note):
        from closure.contact import as_grasp
        from closure.testing import harness as H
        from closure.testing.case import FORMAT, case_id
        from closure.testing.fuzz.files import write_atomic
        from closure.testing.fuzz.shard import to_hex
        from closure.testing.fuzz.shrinking import _jsonable
        from closure.testing.versions import versions

        if self._versions is None:
            self._versions = versions()
        g = as_grasp(P, N, M)
        verdict, margin, raw = H.run_method("check", g.points, g.normals, g.mu)
        margin = margin if margin is not None and math.isfinite(margin) else None
        cid = case_id(g)
        data = {"format": FORMAT, "id": cid,
                "inputs": {"points": to_hex(g.points), "normals": to_hex(g.normals), "mu": to_hex(g.mu)},
                "generator": generator, "signature": None, "original_inputs": None, "note": note,
                "truth": verdict, "results": {"check": {"verdict": verdict, "margin": margin, "raw": _jsonable(raw)}},
                "versions": self._versions}
        if cid not in self.cids:  # the same grasp in other bytes (-0.0, a broadcast mu) is one file
            self.cids.add(cid)
            write_atomic(os.path.join(self.directory, f"{cid}.json"), json.dumps(data, indent=1))
        return f"cases/{cid}.json"

    @property
    def written(self):
        return len(self.cids)
