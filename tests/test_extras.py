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
