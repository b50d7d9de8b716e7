"""closure.verify is independent of the decision code it checks.

`closure.verify` must import nothing from closure.core, closure.exact,
closure.batch, closure.testing, closure.studies or oracles: it is the
independent checker of their certificates. `closure/__init__` imports the
whole package eagerly, so importing ``closure.verify`` the ordinary way
would load everything and prove nothing. Two checks instead:

* at run time: a fresh interpreter gets a bare ``closure`` package (its
  ``__path__`` only, ``__init__`` not run), imports ``closure.verify``,
  verifies real certificates of every kind (so the lazy imports inside
  verify run too), and reports what sys.modules holds;
* statically: every import statement (at any depth, functions included) of
  verify.py and, recursively, of each closure module it reaches, parsed
  with `ast`, which covers paths the certificates above do not take.
"""

from __future__ import annotations

import ast
import json
import os
import subprocess
import sys

import closure
from closure.verdict import Verdict

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(closure.__file__)))
FORBIDDEN = ("closure.core", "closure.exact", "closure.batch", "closure.testing", "closure.studies", "oracles")

# one grasp per kind of certificate: 2-D and 3-D force closure, a 2-D equilibrium (forces and
# wrench), no equilibrium, a 3-D equilibrium with radicands, and one over a real algebraic number
GRASPS = [
    ([[1, 0], [-0.5, 0.8660254037844386], [-0.5, -0.8660254037844386]],
     [[-1, 0], [0.5, -0.8660254037844386], [0.5, 0.8660254037844386]], 0.3),
    ([[1, 0, 0], [-0.5, 0.8660254037844386, 0], [-0.5, -0.8660254037844386, 0]],
     [[-1, 0, 0.2], [0.5, -0.8660254037844386, 0.1], [0.5, 0.8660254037844386, -0.1]], 0.5),
    ([[1, 0], [-1, 0], [0, 1]], [[-1, 0], [1, 0], [0, -1]], 0.0),
    ([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 0, 1], [0, 0, 1], [0, 0, 1]], 0.2),
    ([[4.0, -1.75, 0.5], [3.0, -0.75, -2.5], [1.25, 1.0, -7.75]],
     [[-1.0, 2.0, 2.0], [3.0, -3.0, 1.0], [0.0, -3.0, 1.0]], 2.0),
    ([[-4.5, -6.75, -2], [-0.5, -2.75, -2], [-1.5, -3.75, -2]], [[-1, -2, 0], [3, 2, 2], [1, -3, -1]], 0.5),
]

_CHILD = r"""
import json, os, sys, types
root = sys.argv[1]
pkg = types.ModuleType("closure")
pkg.__path__ = [os.path.join(root, "closure")]   # the package's modules, without running its __init__
sys.modules["closure"] = pkg
target = sys.argv[2]
__import__(target)
cases = json.load(sys.stdin)
if target == "closure.verify":
    from closure.verify import verify
    results = [verify(c["points"], c["normals"], c["mu"], c["cert"]) for c in cases]
else:
    results = []
print(json.dumps({"results": results, "modules": sorted(sys.modules)}))
"""


def _child(target, cases):
    out = subprocess.run([sys.executable, "-c", _CHILD, ROOT, target], input=json.dumps(cases), cwd=ROOT,
                         capture_output=True, text=True, timeout=300, check=True)
    return json.loads(out.stdout)


def _forbidden(modules):
    return sorted(m for m in modules if any(m == f or m.startswith(f + ".") for f in FORBIDDEN))


def test_verify_loads_no_decision_code():
    cases = []
    for p, n, m in GRASPS:
        r = closure.check(p, n, m)
        assert r.certified
        cases.append({"points": p, "normals": n, "mu": m, "cert": r.certificate})
    verdicts = {c["cert"]["verdict"] for c in cases}
    assert verdicts == {v.name for v in (Verdict.FORCE_CLOSURE, Verdict.EQUILIBRIUM, Verdict.NO_EQUILIBRIUM)}
    assert any("radicands" in c["cert"] for c in cases)
    assert any("internal_force" in c["cert"] and "wrench" in c["cert"] for c in cases)
    assert any("algebraic_force" in c["cert"] for c in cases)
    got = _child("closure.verify", cases)
    assert got["results"] == [True] * len(cases)  # it really checked them (no early False)
    assert "closure.checker.algebraic" in got["modules"]  # the lazy import inside verify ran
    assert "closure.checker.format" in got["modules"]
    assert _forbidden(got["modules"]) == []


def test_the_runtime_check_sees_decision_code():
    # the same child, importing the certificate writer instead, reports decision code: the
    # bare-package set-up does not hide imports
    got = _child("closure.core.certificate", [])
    assert "closure.exact.surd" in _forbidden(got["modules"])


def _module_file(name):
    """The source file of a closure module (package: its __init__), or None if not one."""
    parts = name.split(".")
    base = os.path.join(ROOT, *parts)
    for path in (base + ".py", os.path.join(base, "__init__.py")):
        if os.path.isfile(path):
            return path
    return None


def _imports(path, name):
    """Every module an import statement in the file names (relative ones resolved), and for
    ``from a import b`` also a.b (b may be a submodule)."""
    with open(path, encoding="utf-8") as fh:
        tree = ast.parse(fh.read(), path)
    package = name if path.endswith("__init__.py") else name.rpartition(".")[0]
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module
            out.add(mod)
            out.update(f"{mod}.{a.name}" for a in node.names)
    return out


def _closure_imports(start):
    """All modules reached from `start` through closure modules' import statements.

    A module a.b.c also brings in its parent packages, except the top-level
    ``closure`` itself, whose eager __init__ is what this test looks past.
    """
    seen, todo, reached = set(), [start], set()
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        path = _module_file(name)
        if path is None:
            continue
        for mod in _imports(path, name):
            parts = mod.split(".")
            for k in range(2 if parts[0] == "closure" and len(parts) > 1 else 1, len(parts) + 1):
                sub = ".".join(parts[:k])
                if parts[0] == "closure" and _module_file(sub) is None:
                    continue  # a name imported from a module, not a module
                reached.add(sub)
                if parts[0] == "closure" or parts[0] == "oracles":
                    todo.append(sub)
    return reached


def test_verify_imports_statically_no_decision_code():
    reached = _closure_imports("closure.verify")
    # the walk really follows verify's imports
    assert {"closure.contact", "closure.errors", "closure.checker.format", "closure.checker.algebraic"} <= reached
    assert "closure" not in reached  # `from closure import ...` would run the eager __init__
    assert _forbidden(reached) == []


def test_the_static_walk_sees_decision_code():
    assert "closure.exact.surd" in _closure_imports("closure.core.certificate")
    assert "closure.core.decide" in _closure_imports("closure.api")
