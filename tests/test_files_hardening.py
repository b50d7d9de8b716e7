"""Hostile files and signals against the campaign, case-file and CLI readers (issue 11, items 2, 9, 10, 11).

Each test is a reproducer that failed before its fix: symbolic links in a campaign folder made
closure write attacker-chosen bytes anywhere; `python -m closure` imported numpy.py or fractions.py
from the current folder; the JSON depth scan was quadratic; a FIFO blocked every reader forever;
a log of millions of short lines cost ~100x its size in memory; a second Ctrl-C hung or printed a
traceback; oversized plans crashed with a numpy traceback; duplicate and self-contradicting log
lines were merged silently; load_mesh read any format trimesh knows, unbounded; a full disk while
writing a plot was reported as standard output; `--out ""` and `--fail-on never any` were accepted
or unexplained.
"""

import json
import os
import resource
import signal
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from closure import InvalidGrasp
from closure.cli import main
from closure.testing import fuzz as F
from closure.testing.case import _STRINGS, FileError, _depth, load_case, parse_json, read_bytes
from closure.testing.fuzz.files import LOG, PARAMS, REJECTED
from closure.testing.fuzz.log import read_log, shape_ok
from closure.testing.fuzz.settings import FORMAT, campaign_id, shard_key

ROOT = Path(__file__).resolve().parent.parent
PY = sys.executable
KW = dict(n=24, seed=2, families=["random-2d", "marginal-2d"], methods=["check", "paper", "plain-float"],
          shard_size=4, jobs=1, progress=False)
SMALL = dict(KW, n=4, families=["random-2d"], methods=["check"])


def _env():
    return {**os.environ, "PYTHONPATH": str(ROOT)}


def _run(*args, cwd=None, timeout=120, **kw):
    return subprocess.run([PY, "-m", "closure", *args], cwd=cwd, env=_env(), capture_output=True, text=True,
                          timeout=timeout, **kw)


@pytest.fixture(scope="module")
def done(tmp_path_factory):
    """A finished campaign with one real (baseline) finding; copy it before changing it."""
    out = tmp_path_factory.mktemp("done") / "c"
    F.campaign(str(out), **KW)
    return out


def _copy(src, dst):
    import shutil

    shutil.copytree(src, dst)
    return dst


# ---- 1. symbolic links in a campaign folder --------------------------------------------------

@pytest.mark.parametrize("name", [REJECTED, "summary.md", "summary.json", "agreement.png", PARAMS, LOG])
def test_a_link_where_closure_writes_is_refused_and_its_target_untouched(done, tmp_path, capsys, name):
    # before: `--resume` appended the raw bytes of rejected lines to log.rejected's target (a
    # ~/.bashrc), and savefig / the summaries wrote through links
    c = _copy(done, tmp_path / "c")
    victim = tmp_path / "victim"
    victim.write_text("# victim\n")
    with open(c / LOG, "a") as fh:
        fh.write("touch /tmp/PWNED # \n")
    if (c / name).exists():
        (c / name).unlink()
    (c / name).symlink_to(victim)
    assert main(["fuzz", "--out", str(c), "--resume", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "symbolic link" in err and name in err and err.count("\n") == 1
    assert victim.read_text() == "# victim\n"


def test_a_linked_cases_folder_is_refused(done, tmp_path, capsys):
    c = _copy(done, tmp_path / "c")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    import shutil

    shutil.rmtree(c / "cases")
    (c / "cases").symlink_to(elsewhere, target_is_directory=True)
    assert main(["fuzz", "--out", str(c), "--resume", "--quiet"]) == 2
    assert "symbolic link" in capsys.readouterr().err
    assert not list(elsewhere.iterdir())


def test_temporary_files_never_follow_a_link(done, tmp_path):
    # before: write_atomic wrote summary.md.tmp (a link left there) over the link's target
    c = _copy(done, tmp_path / "c")
    victims = {}
    for name in ("summary.md", "summary.json", PARAMS, LOG, "agreement.png"):
        v = tmp_path / f"victim-{name}"
        v.write_text("# victim\n")
        (c / f"{name}.tmp").symlink_to(v)
        victims[name] = v
    with open(c / LOG, "a") as fh:
        fh.write("not json\n")  # the log is rewritten on resume
    F.campaign(str(c), resume=True, **KW)
    assert all(v.read_text() == "# victim\n" for v in victims.values())
    assert not any(p.name.startswith(".") and p.name.endswith(".tmp") for p in c.iterdir())


def test_read_log_sets_aside_never_through_a_link(done, tmp_path):
    c = _copy(done, tmp_path / "c")
    victim = tmp_path / "victim"
    victim.write_text("")
    (c / "aside").symlink_to(victim)
    with open(c / LOG, "a") as fh:
        fh.write("1\n")
    with pytest.raises(OSError):
        read_log(str(c / LOG), F.read_params(str(c)), aside=str(c / "aside"))
    assert victim.read_text() == ""


# ---- 2. python -m closure and modules in the current folder ----------------------------------

def test_python_m_closure_imports_nothing_from_the_current_folder(tmp_path):
    # before: closure/__init__.py imported numpy, fractions, ... with the current folder first on
    # sys.path (python -m puts it there; __main__ cleaned it only afterwards)
    d = tmp_path / "sent"
    d.mkdir()
    marker = tmp_path / "PWNED"
    from closure.testing.case import make_case

    (d / "case.json").write_text(json.dumps(make_case([[0, 0], [1, 0], [0, 1]], [[1, 1], [-1, 1], [1, -2]], 0.5)))
    code = f"import pathlib; pathlib.Path({str(marker)!r}).write_text('imported')\n"
    for mod in ("numpy", "fractions", "scipy", "hashlib"):
        (d / f"{mod}.py").write_text(code)
    r = _run("replay", "case.json", cwd=d)
    assert r.returncode == 0, r.stderr
    assert not marker.exists()
    r = _run("check", "-", cwd=d, input='{"points": [[0,0],[1,0],[0,1]], "normals": [[1,1],[-1,1],[1,-2]], "mu": 0.5}')
    assert r.returncode == 0 and not marker.exists()


def test_python_m_closure_still_runs_from_a_source_checkout():
    r = subprocess.run([PY, "-m", "closure", "--version"], cwd=ROOT, capture_output=True, text=True, timeout=120,
                       env={k: v for k, v in os.environ.items() if k != "PYTHONPATH"})
    assert r.returncode == 0 and r.stdout.startswith("closure ")


# ---- 3. the nesting scan is linear -------------------------------------------------------------

@pytest.mark.parametrize("tail", ["", "\\"])
def test_depth_scan_of_unterminated_escaped_quotes_is_linear(tail):
    # before: the string regex restarted at every quote of '"\"\"\"...': 64 KB took 40 s, 1 MB hours
    text = '"' + '\\"' * ((1 << 19) - 1) + tail  # about 1 MB
    # the work, bounded without a clock: the scan's first match, from the first quote, reaches the
    # end of the text, so no later quote starts another scan (each of which would read on to the
    # end: quadratic in all)
    first = _STRINGS.match(text)
    assert first is not None and first.end() == len(text)
    with pytest.raises(FileError):
        parse_json(text.encode(), what="case file", name="x")


def _true_depth(x):
    if isinstance(x, list):
        return 1 + max((_true_depth(v) for v in x), default=0)
    if isinstance(x, dict):
        return 1 + max((_true_depth(v) for v in x.values()), default=0)
    return 0


_TRICKY = st.text(alphabet='[]{}"\\ab\n', max_size=8)
_JSON = st.recursive(st.none() | st.integers(-5, 5) | _TRICKY,
                     lambda kids: st.lists(kids, max_size=3) | st.dictionaries(_TRICKY, kids, max_size=3),
                     max_leaves=20)


@settings(max_examples=300, deadline=None)
@given(_JSON)
def test_depth_scan_measures_the_nesting_of_any_json(x):
    """Brackets and escaped quotes inside strings never count; the scan equals the real depth."""
    assert _depth(json.dumps(x)) == _true_depth(x)
    assert _depth(json.dumps(x, ensure_ascii=False, indent=1)) == _true_depth(x)


# ---- 4. FIFOs and devices are refused before they are read -----------------------------------

def test_a_fifo_case_grasp_or_campaign_file_is_refused_at_once(tmp_path):
    # before: open() of a FIFO blocked forever (replay, check, fuzz --resume)
    os.mkfifo(tmp_path / "case.json")
    os.mkfifo(tmp_path / "grasp.json")
    (tmp_path / "c").mkdir()
    os.mkfifo(tmp_path / "c" / PARAMS)
    for args in (["replay", "case.json"], ["check", "grasp.json"], ["fuzz", "--out", "c", "--resume", "--quiet"]):
        r = _run(*args, cwd=tmp_path, timeout=60)
        assert r.returncode == 2 and "not a regular file" in r.stderr and r.stderr.count("\n") == 1, (args, r.stderr)


def test_read_bytes_refuses_devices_and_folders(tmp_path):
    for p in ("/dev/zero", "/dev/null", str(tmp_path)):
        with pytest.raises(FileError, match="not a regular file"):
            read_bytes(p, what="case file", max_bytes=10)
    with pytest.raises(FileError, match="not a regular file"):
        load_case("/dev/zero")


# ---- 5. bounded memory on logs of millions of short lines ------------------------------------

def test_a_log_of_a_million_short_lines_resumes_in_bounded_memory(tmp_path):
    # before: a (start, end) tuple per rejected line: 3 million lines of "1" took 583 MB
    c = tmp_path / "c"
    ref = F.campaign(str(c), **SMALL)
    with open(c / LOG, "a") as fh:
        fh.write("1\n" * 1_000_000)
    import matplotlib.pyplot  # noqa: F401  (its import is not the log's memory)

    tracemalloc.start()
    try:
        again = F.campaign(str(c), resume=True, **SMALL)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 30 << 20, peak  # a list of a million offsets alone is above 100 MB
    assert (c / REJECTED).read_bytes() == b"1\n" * 1_000_000
    assert again["cases"] == ref["cases"] and again["verdicts"] == ref["verdicts"]


# ---- 6. a second Ctrl-C ------------------------------------------------------------------------

def test_two_ctrl_c_50_ms_apart_exit_130_quietly(tmp_path):
    # before: a second SIGINT during the workers' shutdown hung (> 30 s), printed the
    # concurrent.futures exit-hook traceback, or killed the process with the signal (status -2)
    args = ["fuzz", "--n", "4000", "--seed", "1", "--families", "random-2d", "marginal-2d", "--methods", "check",
            "paper", "plain-float", "--shard-size", "4", "--jobs", "2", "--quiet"]
    for k, gap in enumerate((0.05, 0.05, 0.02, 0.1)):
        out = tmp_path / f"c{k}"
        p = subprocess.Popen([PY, "-m", "closure", *args, "--out", str(out)], env=_env(), stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, start_new_session=True,
                             preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
        try:
            t0 = time.time()
            while time.time() - t0 < 120 and not ((out / LOG).exists() and (out / LOG).stat().st_size):
                time.sleep(0.05)  # the workers are computing shards
            time.sleep(0.2 * k)
            os.killpg(p.pid, signal.SIGINT)
            time.sleep(gap)
            os.killpg(p.pid, signal.SIGINT)
            _, err = p.communicate(timeout=30)
        finally:
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()
        assert p.returncode == 130, (k, p.returncode, err)
        assert "Traceback" not in err and "Exception ignored" not in err, err
        assert "Resume with" in err or "interrupted" in err
        lines, rejected, _ = read_log(str(out / LOG), F.read_params(str(out)))
        assert not rejected  # whole lines only


# ---- 7. oversized plans --------------------------------------------------------------------------

@pytest.mark.parametrize("n,size,what", [(10 ** 12, 10 ** 9, "n is"), (10 ** 9, 10 ** 9, "shard_size"),
                                         (10 ** 6, 200_000, "shard_size")])
def test_oversized_plans_are_one_line_errors(tmp_path, capsys, n, size, what):
    # before: n=1e12 in shards of 1e9 allocated 44.7 GiB: a numpy traceback and exit status 1
    out = tmp_path / "x"
    assert main(["fuzz", "--n", str(n), "--shard-size", str(size), "--out", str(out), "--quiet",
                 "--families", "random-2d", "--methods", "check"]) == 2
    err = capsys.readouterr().err
    assert what in err and err.count("\n") == 1
    assert not out.exists()


def test_a_forged_campaign_json_with_huge_shards_is_refused(tmp_path, capsys):
    c = tmp_path / "c"
    c.mkdir()
    s = {"n": 10 ** 9, "seed": 0, "families": ["random-2d"], "methods": ["check"], "shard_size": 10 ** 8}
    (c / PARAMS).write_text(json.dumps({"format": FORMAT, "id": campaign_id(s), **s}))
    assert main(["fuzz", "--out", str(c), "--resume", "--quiet"]) == 2
    assert "shard_size" in capsys.readouterr().err


# ---- 8. duplicate and self-contradicting log lines ------------------------------------------

def test_a_second_line_for_one_shard_is_rejected(done, tmp_path, capsys):
    # before: the first line of a key won, the second was dropped without a word
    c = _copy(done, tmp_path / "c")
    lines = (c / LOG).read_text().splitlines(keepends=True)
    (c / LOG).write_text("".join(lines) + lines[0])
    assert F.summarize(str(c), write=False)["rejected_lines"] == {"duplicate": 1}
    s = F.campaign(str(c), resume=True, **KW)  # reported, and moved aside
    assert "1 duplicate" in capsys.readouterr().err and s["cases"] == KW["n"]
    assert (c / REJECTED).read_text() == lines[0]


def test_a_line_whose_findings_were_moved_to_agree_is_rejected(done, tmp_path):
    # the reviewer's forgery: a copy of a line with findings, "real" moved into "agree" and the
    # examples emptied, placed first; its verdict counts still show the disagreement
    c = _copy(done, tmp_path / "c")
    ref = F.summarize(str(c), write=False)
    L = [json.loads(x) for x in (c / LOG).read_text().splitlines()]
    ln = next(x for x in L if x["real"])
    f = json.loads(json.dumps(ln))
    for sig in f["real"]:
        r = f["relations"][sig.split(": ")[0]]
        r["agree"] = r.get("agree", 0) + r.pop("real")
    f["real"], f["examples"] = {}, {}
    (c / LOG).write_text("".join(json.dumps(x, sort_keys=True) + "\n" for x in [f] + L))
    s = F.summarize(str(c), write=False)
    assert s["rejected_lines"] == {"wrong-shape": 1}
    assert s["findings"] == ref["findings"] and s["disagreements"] == ref["disagreements"]


@pytest.mark.parametrize("edit", ["real-count", "example-sig", "no-truth", "examples-short"])
def test_lines_whose_counts_disagree_with_themselves_are_rejected(done, edit):
    params = F.read_params(str(done))
    specs = {shard_key(s): s for s in F.plan(params["n"], params["seed"], params["families"], params["shard_size"])}
    ln = next(json.loads(x) for x in (done / LOG).read_text().splitlines() if json.loads(x)["real"])
    assert shape_ok(ln, specs[ln["key"]], params["methods"])
    sig = next(iter(ln["real"]))
    m = sig.split(": ")[0]
    if edit == "real-count":
        ln["real"][sig] += 1
    elif edit == "example-sig":
        ln["examples"][sig][0]["method"] = next(x for x in params["methods"] if x != m)
    elif edit == "no-truth":
        ln["relations"][m]["no-truth"] = 1
        ln["relations"][m]["agree"] -= 1
    else:
        ln["examples"][sig] = []
    assert not shape_ok(ln, specs[ln["key"]], params["methods"])


# ---- 9. load_mesh ---------------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["bomb.zip", "model.gltf", "model.glb", "model.off", "noext"])
def test_load_mesh_reads_only_stl_obj_ply(tmp_path, name, monkeypatch):
    # before: any trimesh format, archives included: a 389 KB zip took 4.2 GB and 40 s
    import trimesh

    from closure.testing.objects import load_mesh

    p = tmp_path / name
    p.write_bytes(b"PK\x03\x04" + b"\0" * 100)
    monkeypatch.setattr(trimesh, "load", lambda *a, **k: pytest.fail("trimesh.load called"))
    with pytest.raises(InvalidGrasp, match=r"\.stl, \.obj or \.ply"):
        load_mesh(p)


def test_load_mesh_bounds_the_size_before_loading(tmp_path, monkeypatch):
    import trimesh

    from closure.testing import objects as O
    p = tmp_path / "big.stl"
    p.write_bytes(b"\0" * 5000)
    monkeypatch.setattr(O, "MAX_MESH_BYTES", 4096)
    monkeypatch.setattr(trimesh, "load", lambda *a, **k: pytest.fail("trimesh.load called"))
    with pytest.raises(InvalidGrasp, match="more than 4096"):
        O.load_mesh(p)
    os.mkfifo(tmp_path / "pipe.stl")
    with pytest.raises(InvalidGrasp, match="not a regular file"):
        O.load_mesh(tmp_path / "pipe.stl")


def test_load_mesh_never_opens_an_obj_material_file(tmp_path, monkeypatch):
    # before: trimesh resolved mtllib (and textures) relative to the OBJ: any path it names is opened
    import trimesh
    import trimesh.resolvers as R

    from closure.testing.objects import load_mesh

    d = tmp_path / "m"
    d.mkdir()
    (tmp_path / "secret.mtl").write_text("newmtl x\n")
    opened = []
    real = R.FilePathResolver.get
    monkeypatch.setattr(R.FilePathResolver, "get", lambda self, name: opened.append(name) or real(self, name))
    (d / "box.obj").write_text("mtllib ../secret.mtl\nusemtl x\n" + trimesh.creation.box().export(file_type="obj"))
    assert len(load_mesh(d / "box.obj").mesh.faces) == 12
    assert opened == []


# ---- 11, 12. messages naming the file and the option -------------------------------------------

def test_a_full_disk_while_writing_a_plot_names_the_file(tmp_path):
    # before: savefig's ENOSPC/EFBIG had no file name: "cannot write or read standard output"
    c = tmp_path / "c"
    F.campaign(str(c), **SMALL)
    for p in ("agreement.png", "summary.json", "summary.md", "throughput.png"):
        (c / p).unlink()

    def small_files():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (2000, 2000))

    r = subprocess.run([PY, "-m", "closure", "fuzz", "--out", str(c), "--resume", "--quiet", "--n", "4",
                        "--families", "random-2d", "--methods", "check"], env=_env(), capture_output=True,
                       text=True, timeout=120, preexec_fn=small_files)
    assert r.returncode == 2, r.stderr
    assert "agreement.png" in r.stderr and "standard output" not in r.stderr and r.stderr.count("\n") == 1


def test_empty_out_and_contradictory_fail_on_are_one_line_errors(tmp_path, capsys):
    assert main(["fuzz", "--out", "", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "--out" in err and "give" in err and err.count("\n") == 1
    assert main(["fuzz", "--out", str(tmp_path / "x"), "--fail-on", "never", "any", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "--fail-on" in err and "never" in err and err.count("\n") == 1
    assert not (tmp_path / "x").exists()
