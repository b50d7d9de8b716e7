"""Fuzzing campaigns: seeded shards, an append-only log, resume, summary, case files.

A campaign is ``n`` cases spread over families; family f's cases are
split into shards ``(f, seed, shard)`` of ``shard_size`` consecutive indices.
Each shard runs every method (`closure.testing.harness`) and appends one JSON line
to ``OUT/log.jsonl``, flushed and fsynced, so a campaign killed at any
moment (``kill -9`` included) loses at most the shards in flight; ``resume``
sets a torn last line aside, skips the shards already logged and runs the
rest. Ctrl-C stops a campaign within seconds (`Interrupted`). The summary
is computed from the log alone, in shard order, so a resumed campaign ends
with exactly the summary of an uninterrupted one (timings, kept apart under
``"speed"``, excepted). Findings are counted per class of method
(`closure.testing.harness.method_class`) for the report and ``--fail-on``.

A campaign folder is data (see `closure.testing.fuzz.log`):
reading it imports nothing, every file is read with a bound, and a log line
counts only if it carries the campaign's id and the exact shape
`run_shard` writes.

Real disagreements are counted per signature (method, truth, answer,
family); the first ``KEEP`` examples of each, in shard order, are shrunk
(`shrink`) and written as case files under ``OUT/cases/``, named by their
id (a hash of the inputs), so repeats of one small case are one file.

Modules, each importing only those above it:

    files       the folder's file names; whole-file writes, no symbolic links
    settings    campaign.json (settings, campaign id) and the plan of shards
    shard       one shard run, and the log line it gives (`run_shard`)
    log         the append-only log: appending, reading with bounds, checking lines
    shrinking   shrinking a disagreement, writing case files
    summary     the summary from the log; findings and --fail-on
    run         `campaign`: workers, dask, Ctrl-C (`Interrupted`)
"""

from closure.testing.fuzz.run import Interrupted, campaign
from closure.testing.fuzz.settings import DEFAULT_N, plan, read_params
from closure.testing.fuzz.shard import run_shard
from closure.testing.fuzz.shrinking import shrink, write_case
from closure.testing.fuzz.summary import FAIL_ON, failing, findings, summarize

__all__ = ["plan", "run_shard", "campaign", "summarize", "shrink", "write_case", "read_params", "findings",
           "failing", "Interrupted", "DEFAULT_N", "FAIL_ON"]
