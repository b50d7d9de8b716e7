"""Optional dependencies: checking grasps needs neither the plotting stack nor the mesh library,
and a feature that needs one says which extra installs it (pyproject.toml: plot, mesh, all)."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# a meta-path finder that makes the named top-level packages impossible to import
BLOCK = """
import sys
class _Block:
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in {blocked!r}:
            raise ImportError('blocked: ' + name)
sys.meta_path.insert(0, _Block())
"""


def _run(code, blocked=()):
    return subprocess.run([sys.executable, "-c", BLOCK.format(blocked=set(blocked)) + code], cwd=ROOT,
                          capture_output=True, text=True, timeout=600)


def test_checking_grasps_imports_no_plotting_or_mesh_library():
    run = _run("import numpy as np, closure\n"
               "r = closure.check([[0, 0], [1, 0], [0, 1]], [[0, 1], [-1, 0], [1, -1]], 0.5)\n"
               "assert closure.verify([[0, 0], [1, 0], [0, 1]], [[0, 1], [-1, 0], [1, -1]], 0.5, r.certificate)\n"
               "closure.check_batch(np.random.rand(4, 3, 3), np.random.rand(4, 3, 3), 0.5, kernel='numpy')\n"
               "print(sorted(m for m in ('matplotlib', 'trimesh', 'rtree', 'networkx') if m in sys.modules))")
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "[]"


def test_check_works_with_the_extras_missing():
    run = _run("import closure\n"
               "print(closure.check([[0, 0], [1, 0], [0, 1]], [[0, 1], [-1, 0], [1, -1]], 0.5).verdict.name)",
               blocked=("matplotlib", "trimesh", "rtree", "networkx"))
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() in ("FORCE_CLOSURE", "EQUILIBRIUM", "NO_EQUILIBRIUM")


def test_plotting_without_matplotlib_names_the_plot_extra():
    run = _run("from closure.studies.plot import grasp_figure\n"
               "from closure.errors import MissingExtra\n"
               "try:\n"
               "    grasp_figure([[0, 0], [1, 0], [0, 1]], [[0, 1], [-1, 0], [1, -1]], [0.5] * 3)\n"
               "except MissingExtra as e:\n"
               "    print('ok', isinstance(e, ImportError), e)\n", blocked=("matplotlib",))
    assert run.returncode == 0, run.stderr
    assert run.stdout.startswith("ok True") and "closure[plot]" in run.stdout


def test_meshes_without_trimesh_name_the_mesh_extra(tmp_path):
    stl = tmp_path / "m.stl"
    stl.write_bytes(b"solid m\nendsolid m\n")
    run = _run("from closure.testing.objects import load_mesh\n"
               "from closure.errors import MissingExtra\n"
               "try:\n"
               f"    load_mesh({str(stl)!r})\n"
               "except MissingExtra as e:\n"
               "    print('ok', e)\n", blocked=("trimesh",))
    assert run.returncode == 0, run.stderr
    assert run.stdout.startswith("ok") and "closure[mesh]" in run.stdout


def test_a_campaign_report_without_matplotlib_has_no_plots_and_says_why():
    run = _run("from closure.testing.report import plots\n"
               "print(plots({}, '.'))\n", blocked=("matplotlib",))
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "{}"


def test_a_campaign_without_trimesh_leaves_the_mesh_family_out_and_says_so(tmp_path):
    run = _run("import sys\nfrom closure.cli import main\n"
               "sys.exit(main(['fuzz', '--n', '27', '--quiet', '--methods', 'check', "
               f"'--out', {str(tmp_path / 'c')!r}]))",
               blocked=("trimesh",))
    assert run.returncode == 0, run.stderr
    assert "mesh family needs trimesh" in run.stderr and "closure[mesh]" in run.stderr
    import json

    families = json.loads((tmp_path / "c" / "campaign.json").read_text())["families"]
    assert "mesh" not in families and "box" in families


def test_a_missing_extra_is_a_one_line_error_of_the_command(tmp_path):
    grasp = tmp_path / "g.json"
    grasp.write_text('{"points": [[0, 0], [1, 0], [0, 1]], "normals": [[0, 1], [-1, 0], [1, -1]], "mu": 0.5}')
    run = _run("import sys\nfrom closure.cli import main\n"
               f"sys.exit(main(['plot', {str(grasp)!r}, '--output', {str(tmp_path / 'g.png')!r}]))",
               blocked=("matplotlib",))
    assert run.returncode == 2, run.stderr
    assert run.stderr.startswith("closure: error:") and "closure[plot]" in run.stderr
    assert "Traceback" not in run.stderr


def test_resuming_a_campaign_with_the_mesh_family_without_trimesh_stops_at_once(tmp_path):
    out = tmp_path / "c"
    from closure.cli import main

    assert main(["fuzz", "--n", "27", "--quiet", "--methods", "check", "--families", "mesh", "box",
                 "--out", str(out)]) == 0
    run = _run("import sys\nfrom closure.cli import main\n"
               f"sys.exit(main(['fuzz', '--resume', '--quiet', '--out', {str(out)!r}]))", blocked=("trimesh",))
    assert run.returncode == 2 and run.stderr.count("\n") == 1, run.stderr
    assert "closure[mesh]" in run.stderr and "leaves it out" not in run.stderr
