"""The result type shared by `closure.check` and every oracle."""

from __future__ import annotations

from dataclasses import dataclass, field

from closure.verdict import Verdict

__all__ = ["Result"]


@dataclass(frozen=True)
class Result:
    """A verdict with its evidence.

    verdict      closure.Verdict
    certified    True iff `certificate` proves the verdict (closure.verify)
    certificate  JSON-ready evidence (docs/design.md, section "Certificates"), or None
    method       which procedure answered ("exact", "paper", an oracle name)
    details      what the procedure measured (filter counts, cone classes,
                 margins, solver status...); JSON-ready
    settings     the options and tolerances used; JSON-ready
    reason       why an oracle answered UNKNOWN, else None
    """

    verdict: Verdict
    certified: bool
    certificate: dict | None
    method: str
    details: dict = field(default_factory=dict)
    settings: dict = field(default_factory=dict)
    reason: str | None = None

    def to_dict(self) -> dict:
        return {
            "verdict": self.verdict.name,
            "code": int(self.verdict),
            "certified": self.certified,
            "method": self.method,
            "certificate": self.certificate,
            "details": self.details,
            "settings": self.settings,
            "reason": self.reason,
        }
