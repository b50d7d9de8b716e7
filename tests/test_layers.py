"""The folder tree is the architecture: each layer imports only the layers below it.

Every import statement of every module of closure/ and oracles/ (at any depth, inside functions
too: the lazy imports are where upward imports would hide) is parsed with `ast` and mapped to its
layer (docs/design.md, section "Architecture"). ``from closure import __version__`` is the one
import of the package root allowed below the top (the version string lives there); a bare
``import closure`` reaches the whole flat API, the top layer. Imports by string
(`importlib.import_module`) are not seen here: closure makes them only for plug-ins named on the
command line (`oracles.registry`), optional libraries (`closure.errors.import_extra`) and the
oracle modules, lazily (`oracles/__init__`).
"""

from __future__ import annotations

import ast
import os

import closure

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(closure.__file__)))

# lowest first; a module may import its own layer and any layer before it
LAYERS = [
    ("model", ("closure.errors", "closure.verdict", "closure.contact", "closure.result")),
    ("exact", ("closure.exact",)),
    ("checker", ("closure.checker", "closure.verify")),
    ("core", ("closure.core",)),
    ("batch", ("closure.batch",)),
    ("api", ("closure.api",)),
    ("testing", ("closure.testing", "oracles")),
    ("studies", ("closure.studies",)),
    ("audit", ("closure.audit",)),
    ("cli", ("closure.cli", "closure.__main__", "closure")),
]


def layer(module: str) -> int:
    best = None
    for i, (_, prefixes) in enumerate(LAYERS):
        for p in prefixes:
            if module == p or module.startswith(p + "."):
                if best is None or len(p) > best[1]:
                    best = (i, len(p))
    assert best is not None, module
    return best[0]


def modules():
    for top in ("closure", "oracles"):
        for dirpath, _, files in os.walk(os.path.join(ROOT, top)):
            for f in files:
                if f.endswith(".py"):
                    path = os.path.join(dirpath, f)
                    rel = os.path.relpath(path, ROOT)[:-3].replace(os.sep, ".")
                    yield (rel[:-9] if rel.endswith(".__init__") else rel), path


def imports(name, path):
    """(target module, line, imported names) of every import of the closure and oracles packages."""
    tree = ast.parse(open(path, encoding="utf-8").read())
    package = name if path.endswith("__init__.py") else name.rpartition(".")[0]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield a.name, node.lineno, ()
        elif isinstance(node, ast.ImportFrom):
            mod = node.module or ""
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                mod = ".".join(base + ([mod] if mod else []))
            names = tuple(a.name for a in node.names)
            yield mod, node.lineno, names
            for n in names:  # `from closure.core import cone` imports closure.core.cone
                yield f"{mod}.{n}", node.lineno, ("?",)


def test_every_import_goes_to_the_same_or_a_lower_layer():
    bad = []
    for name, path in modules():
        here = layer(name)
        for target, line, names in imports(name, path):
            if not (target == "closure" or target.startswith(("closure.", "oracles"))):
                continue
            if names == ("?",) and not os.path.exists(os.path.join(ROOT, *target.split("."))) and \
                    not os.path.exists(os.path.join(ROOT, *target.split(".")) + ".py"):
                continue  # a name, not a submodule
            if target == "closure" and names and set(names) == {"__version__"}:
                continue
            if layer(target) > here:
                bad.append(f"{name}:{line} ({LAYERS[here][0]}) imports {target} ({LAYERS[layer(target)][0]})")
    assert bad == []


def test_the_core_never_imports_the_oracles():
    for name, path in modules():
        if name.startswith(("closure.core", "closure.exact", "closure.checker", "closure.batch")):
            assert not [t for t, _, _ in imports(name, path) if t.startswith("oracles")], name


def test_only_the_registry_and_the_extras_import_by_string():
    users = sorted(name for name, path in modules() if "import_module" in open(path, encoding="utf-8").read())
    # oracles/__init__ imports only its own submodules that way (lazily, on first use)
    assert users == ["closure.errors", "oracles", "oracles.registry"]


def test_the_layer_check_sees_an_upward_import(tmp_path):
    # the walk above is only worth something if it finds a violation: a core module importing the harness
    src = tmp_path / "m.py"
    src.write_text("def f():\n    from closure.testing import harness\n")
    found = [(t, layer(t)) for t, _, _ in imports("closure.core.m", str(src)) if t.startswith("closure")]
    assert any(lay > layer("closure.core.m") for _, lay in found)
