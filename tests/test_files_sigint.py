"""Ctrl-C stops `closure fuzz` within seconds: exit 130, a consistent log, the resume command (issue 11, item 9).

On main the first SIGINT froze the progress bar while the workers kept computing, the second printed a
traceback from ProcessPoolExecutor.shutdown and hung. Now the workers ignore SIGINT, the parent
cancels the queue and terminates them, the log holds whole lines only, and the message gives the
exact command that resumes the campaign.
"""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from closure.testing import fuzz as F
from closure.testing.fuzz.files import LOG
from closure.testing.fuzz.log import read_log

ROOT = Path(__file__).resolve().parent.parent
ARGS = ["--n", "60", "--seed", "5", "--families", "random-2d", "marginal-2d", "--methods", "check", "paper",
        "plain-float", "--shard-size", "3", "--quiet"]


def _env():
    return {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), str(ROOT / "tests")])}


def _children(pid):
    """Pids of the processes whose parent is `pid` (Linux /proc)."""
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                stat = (d / "stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                out.append(int(d.name))
    return out


def _alive(pid):
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"


def _strip(summary):
    s = json.loads(json.dumps(summary))
    s.pop("speed", None)
    s.pop("plots", None)
    return s


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc to find the workers")
@pytest.mark.parametrize("jobs,to", [("2", "group"), ("2", "parent"), ("1", "parent")])
def test_one_sigint_stops_the_campaign_and_it_resumes(tmp_path, jobs, to):
    """to="group": Ctrl-C in a terminal (the workers get it too); "parent": kill -INT of the main process."""
    out = tmp_path / "camp"
    log = out / LOG
    # start_new_session: the signal goes to this process only, as `kill -INT` would send it
    proc = subprocess.Popen([sys.executable, "-m", "closure", "fuzz", "--out", str(out), "--jobs", jobs, *ARGS],
                            env=_env(), cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    deadline = time.time() + 300  # the first run in a fresh worktree compiles the kernels
    while time.time() < deadline and (not log.exists() or log.read_bytes().count(b"\n") < 2):
        time.sleep(0.05)
    assert proc.poll() is None, proc.communicate()
    workers = _children(proc.pid)
    if to == "group":
        os.killpg(proc.pid, signal.SIGINT)
    else:
        proc.send_signal(signal.SIGINT)
    try:
        stdout, stderr = proc.communicate(timeout=20)
    except subprocess.TimeoutExpired:
        proc.kill()
        raise AssertionError("closure fuzz did not stop within 20 s of one SIGINT") from None
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr and "KeyboardInterrupt" not in stderr
    assert "--resume" in stderr and str(out) in stderr
    time.sleep(0.5)
    assert not [w for w in workers if _alive(w)], "worker processes still running"
    # the log: whole lines only, every one a line of this campaign
    raw = log.read_bytes()
    assert raw.endswith(b"\n")
    lines = raw.splitlines()
    assert 2 <= len(lines) < len(F.plan(60, 5, ["random-2d", "marginal-2d"], 3))
    params = F.read_params(str(out))
    good, rejected, _ = read_log(str(log), params)
    assert len(good) == len(lines) and not rejected
    # the printed command resumes it, and the summary is an uninterrupted run's
    again = stderr.split("Resume with: ", 1)[1].strip().split()
    assert again[again.index("fuzz"):] == ["fuzz", "--out", str(out), "--resume"]
    done = subprocess.run([sys.executable, "-m", "closure", *again[again.index("fuzz"):], "--quiet"], env=_env(),
                          cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    whole = F.campaign(str(tmp_path / "whole"), n=60, seed=5, families=["random-2d", "marginal-2d"],
                       methods=["check", "paper", "plain-float"], shard_size=3, progress=False)
    assert _strip(json.loads((out / "summary.json").read_text())) == _strip(whole)
