"""Auditing a planner's grasps: certified verdicts, the claimed x certified table, the miscalled rows
with case files, and certificates (docs/design.md, section "Auditing").

    claims      a planner's claims (bools, verdicts, scores with a threshold) as codes
    readers     .npz, .npy, .jsonl and .csv files of grasps, chunk by chunk, bounded
    summary     counts, the confusion table, miscalls; summary.md and the PNG
    cases       case files of miscalled grasps, which `closure replay` re-checks
    run         `audit` (arrays in, a report out) and `audit_file` (a file in, a folder out)
"""

from closure.audit.run import AuditReport, Interrupted, audit, audit_file

__all__ = ["audit", "audit_file", "AuditReport", "Interrupted"]
