"""Running a campaign: the folder checks, its shards on processes, threads or dask, Ctrl-C.

`campaign` runs the shards not yet in the log (one process, a pool of spawned workers, or a
dask.distributed cluster), appends each line as it completes, and writes the summary. Ctrl-C
stops it within seconds: the workers ignore SIGINT and are terminated, a log line being written
is finished first, and `Interrupted` says how far it got.
"""

from __future__ import annotations

import json
import os
import signal
import sys
import time

from closure.errors import InvalidArgument, MissingExtra
from closure.testing import harness as H
from closure.testing.fuzz.files import (
    LOG,
    PARAMS,
    REJECTED,
    check_folder,
    naming,
    open_nofollow,
    write_atomic,
)
from closure.testing.fuzz.log import REJECT_KINDS, append, read_log
from closure.testing.fuzz.settings import (
    DEFAULT_N,
    SETTINGS,
    check_settings,
    is_int,
    new_params,
    plan,
    read_params,
    shard_key,
)
from closure.testing.fuzz.shard import run_shard
from closure.testing.fuzz.summary import summarize
from closure.testing.generators import FAMILIES, family_names
from closure.testing.interrupt import SigintDeferred, stop_pool


class Interrupted(KeyboardInterrupt):
    """A campaign stopped by Ctrl-C: every finished shard is in the log; resume with --resume."""

    def __init__(self, out, done, total, plugins):
        super().__init__(f"campaign {out} interrupted after {done} of {total} cases")
        self.out, self.done, self.total, self.plugins = out, done, total, list(plugins)


def _prepare_folder(out, resume):
    """Settings already in `out` (None for a new campaign); refuses folders that are not ours
    (InvalidArgument: --out names no campaign; FileError: a file in it is not what it claims)."""
    if os.path.lexists(out) and not os.path.isdir(out):
        raise InvalidArgument(f"out {out!r} is a file, not a folder: give a new folder (or a campaign folder) "
                              "for --out")
    if not os.path.isdir(out):
        if resume:
            raise InvalidArgument(f"out {out!r} holds no campaign to resume (no such folder)")
        return None
    check_folder(out)
    if not os.path.lexists(os.path.join(out, PARAMS)):
        if resume:
            raise InvalidArgument(f"out {out!r} holds no campaign to resume (no {PARAMS})")
        if os.listdir(out):
            raise InvalidArgument(f"out {out!r} is a folder that is not a closure campaign (no {PARAMS}) and not "
                                  "empty: nothing was touched; give a new or empty folder for --out")
        return None
    return read_params(out)


def campaign(out, *, n=DEFAULT_N, seed=0, families=None, methods=None, shard_size=25, jobs=1, resume=False,
             scheduler=None, progress=True, contacts=(3,)):
    """Run (or resume) a campaign into directory `out`; returns the summary dict.

    Without `families`, the families whose grasps have one of the contact counts `contacts` (the
    three-contact families by default: the campaign as it always was); campaign.json records the
    families, so the counts need not be given again to resume.

    Plug-ins (module:function) are imported only from `methods`, the
    caller's list: a resumed campaign that used one needs it there again.
    Ctrl-C stops it within seconds (workers ignore SIGINT and are
    terminated) and raises `Interrupted` (a KeyboardInterrupt).
    """
    from closure.testing.case import FileError

    families = list(families or family_names(contacts))
    if not families:
        counts = sorted({f.contacts for f in FAMILIES.values()})
        raise InvalidArgument(f"contacts is {contacts!r}: no family has that many contacts (choose from "
                              f"{', '.join(map(str, counts))})")
    given = list(methods or H.DEFAULT_METHODS)
    for f in families:
        if f not in FAMILIES:
            raise InvalidArgument(f"family {f!r}: choose from {', '.join(FAMILIES)}")
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise InvalidArgument(f"n is {n!r}: give a positive integer")
    if not is_int(shard_size, 1) or not is_int(jobs, 1):
        raise InvalidArgument("shard_size and jobs must be >= 1")
    for m in given:
        if not H.is_plugin(m):
            H.resolve(m)  # unknown names fail here, before any work
    old = _prepare_folder(out, resume)
    params = new_params(n, seed, families, given, shard_size)
    if old is not None and resume:
        params = old  # --resume continues the campaign as it was started
        missing = [m for m in old["methods"] if H.is_plugin(m) and m not in given]
        if missing:
            raise FileError(f"the campaign in {out!r} used the plug-in {', '.join(missing)}: resume it with "
                            + " ".join(f"--method {m}" for m in missing)
                            + " (method names read from campaign.json are never imported)")
    elif old is not None and old["id"] != params["id"]:
        raise InvalidArgument(f"out {out!r} holds a campaign with other settings (n={old['n']}, "
                              f"seed={old['seed']}, ...): continue it with --resume, or choose a new --out")
    # the settings given (InvalidArgument), or those of the campaign resumed (FileError: read_params
    # has already checked them)
    check_settings(params, "campaign settings", FileError if params is old else InvalidArgument)
    n, seed, families, methods, shard_size = (params[k] for k in SETTINGS)
    plugins = H.load_plugins(methods)  # only names the caller gave (checked above for a resume)
    ppath, lpath = os.path.join(out, PARAMS), os.path.join(out, LOG)
    os.makedirs(out, exist_ok=True)
    if old is None:
        write_atomic(ppath, json.dumps(params, indent=1) + "\n")
    # rejected lines are appended to log.rejected as they are read; the log is then rewritten atomically
    lines, rejected, _ = read_log(lpath, params, aside=os.path.join(out, REJECTED))
    if rejected:
        write_atomic(lpath, "".join(json.dumps(ln, sort_keys=True) + "\n" for ln in lines))
        kinds = ", ".join(f"{rejected[k]} {k}" for k in REJECT_KINDS if rejected[k])
        print(f"closure fuzz: {sum(rejected.values())} log lines did not belong to this campaign or were "
              f"incomplete ({kinds}): not counted, moved to {os.path.join(out, REJECTED)}", file=sys.stderr)
    done = {line["key"] for line in lines}
    specs = [s for s in plan(n, seed, families, shard_size) if shard_key(s) not in done]
    cases_done = n - sum(s["count"] for s in specs)
    bar = None
    if progress:
        from tqdm import tqdm

        # disable=None: no bar unless standard error is a terminal (no bar text in logs or CI output)
        bar = tqdm(total=n, initial=cases_done, unit="case", dynamic_ncols=True, desc="closure fuzz",
                   disable=None)
    real_so_far = sum(sum(line["real"].values()) for line in lines)
    t_start = time.perf_counter()
    try:
        with naming(lpath), SigintDeferred() as guard, \
                open_nofollow(lpath, os.O_WRONLY | os.O_APPEND | os.O_CREAT, "a") as fh:
            gen = _execute(specs, methods, jobs, scheduler, list(plugins))
            try:
                for line in gen:
                    append(fh, {**line, "campaign": params["id"]}, guard)
                    cases_done += line["n"]
                    real_so_far += sum(line["real"].values())
                    if bar is not None:
                        bar.update(line["n"])
                        bar.set_postfix(disagreements=real_so_far)
            finally:
                gen.close()  # on Ctrl-C: cancels the queued shards and terminates the workers
    except KeyboardInterrupt:
        if bar is not None:
            bar.close()
        raise Interrupted(out, cases_done, n, list(plugins)) from None
    if bar is not None:
        bar.close()
    try:
        return summarize(out, wall_seconds=time.perf_counter() - t_start, plugins=plugins)
    except KeyboardInterrupt:  # while shrinking: the log is complete, a resume writes the summary
        raise Interrupted(out, cases_done, n, list(plugins)) from None




def _worker_init():
    # Ctrl-C in a terminal signals the whole process group: the workers leave it to the parent,
    # which cancels the queue and terminates them (no half-finished work, no tracebacks)
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _execute(specs, methods, jobs, scheduler, plugins=()):
    """Yield shard lines as they complete (in any order). Closing the generator early (Ctrl-C)
    cancels what is queued and stops the workers."""
    if not specs:
        return
    if scheduler is not None:
        try:
            from distributed import Client, as_completed
        except ImportError:
            raise MissingExtra("--scheduler needs dask.distributed, which is not installed: pip install "
                               "'closure[dask]'") from None

        try:
            client = scheduler if isinstance(scheduler, Client) else Client(scheduler)
        except (OSError, ValueError, TypeError) as exc:  # TimeoutError is an OSError
            raise InvalidArgument(f"--scheduler {scheduler!r:.80}: cannot connect ({exc})") from None
        futures = []
        try:
            futures = client.map(run_shard, specs, methods=methods, plugins=plugins, pure=False)
            for fut in as_completed(futures):
                yield fut.result()
        finally:
            client.cancel(futures)
            if client is not scheduler:
                client.close()
        return
    if jobs == 1:
        for s in specs:
            yield run_shard(s, methods, plugins=plugins)
        return
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    ex = ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn"),
                             initializer=_worker_init)
    finished = False
    futs = []
    try:
        threads = max(1, (os.cpu_count() or 1) // jobs)
        futs = [ex.submit(run_shard, s, methods, threads, plugins=plugins) for s in specs]
        for f in as_completed(futs):
            yield f.result()
        finished = True
    finally:
        stop_pool(ex, futs, finished)
