"""The methods closure knows, found through the ``closure.methods`` entry points.

An entry point names a `oracles.method.Method` (or a plain function with the
signature of `closure.check`) as ``module:attribute``; pyproject.toml declares
closure's own (`BUILTIN`) under ``[project.entry-points."closure.methods"]``
and a plug-in package declares its own the same way.

The built-in table is authoritative for closure's own names: an editable
install made from another checkout carries that checkout's entry points (or
none), so the installed metadata may be missing or stale. An entry point
that names a built-in is therefore only compared with the table (never
loaded in its place); every other installed name is a plug-in. Listing the
methods reads metadata only: a method's module is imported when the method
is asked for (`load`), and a plug-in only when a person named it (the
harness's ``--method``), never because a file (case file, campaign log)
names it.
"""

from __future__ import annotations

import functools
import importlib
import importlib.metadata

__all__ = ["GROUP", "BUILTIN", "OPT_IN", "builtin_names", "installed", "plugin_names", "source", "load", "load_target",
           "clear"]

GROUP = "closure.methods"

#: closure's own methods, in the harness's order: name -> "module:attribute"
#: (pyproject.toml declares the same entry points; tests/test_methods.py holds them equal)
BUILTIN = {
    "socp": "oracles.socp:METHOD",
    "socp-cvxpy": "oracles.socp:METHOD_CVXPY",
    "hull-inner": "oracles.hull:INNER",
    "hull-outer": "oracles.hull:OUTER",
    "lp": "oracles.lp:METHOD",
    "graspit": "oracles.peers:GRASPIT",
    "dexnet": "oracles.peers:DEXNET",
    "graspit-qhull": "oracles.conventions.graspit:METHOD",
    "dexnet-qp": "oracles.conventions.dexnet:QP",
    "dexnet-ferrari-canny": "oracles.conventions.dexnet:FERRARI_CANNY",
    "dexnet-antipodal": "oracles.conventions.dexnet:ANTIPODAL",
    "graspnet-soft": "oracles.conventions.graspnet:METHOD",
    "frogger-min-weight": "oracles.conventions.frogger:MIN_WEIGHT",
    "frogger-ferrari-canny": "oracles.conventions.frogger:FERRARI_CANNY",
}

#: built-in methods a campaign runs only when named (``--methods``): the code-faithful peer conventions
#: (oracles/conventions/), tens of milliseconds a grasp each, beyond what the default campaign's minute holds
OPT_IN = ("graspit-qhull", "dexnet-qp", "dexnet-ferrari-canny", "dexnet-antipodal", "graspnet-soft",
          "frogger-min-weight", "frogger-ferrari-canny")

_LOADED: dict = {}


def builtin_names() -> tuple:
    return tuple(BUILTIN)


@functools.lru_cache(maxsize=1)
def installed() -> dict:
    """{name: "module:attribute"} of the installed entry points of the group (metadata only)."""
    try:
        eps = importlib.metadata.entry_points(group=GROUP)
    except Exception:  # broken metadata of some installed distribution: no plug-ins, the table stands
        return {}
    return {ep.name: ep.value for ep in sorted(eps, key=lambda e: e.name)}


def source() -> str:
    """Where closure's own methods come from: "entry points" when the installed ones equal the
    table, else "built-in table" (they are missing or stale)."""
    eps = installed()
    return "entry points" if all(eps.get(k) == v for k, v in BUILTIN.items()) else "built-in table"


def plugin_names() -> tuple:
    """Installed names that are not closure's own (sorted)."""
    return tuple(n for n in installed() if n not in BUILTIN)


def load_target(target):
    """Import ``module:attribute`` and return it (a `Method`, or a plain function with the
    signature of `closure.check`). ImportError and AttributeError pass to the caller, which
    names the method (and checks that it is callable)."""
    mod, _, attr = target.partition(":")
    obj = importlib.import_module(mod)
    for part in attr.split("."):
        obj = getattr(obj, part)
    return obj


def load(name):
    """The method registered as `name` (built-in: a `Method`; an installed plug-in: what its
    entry point names), imported on first use. KeyError if no such name is registered."""
    if name in _LOADED:
        return _LOADED[name]
    target = BUILTIN.get(name) or installed()[name]
    m = load_target(target)
    _LOADED[name] = m
    return m


def clear() -> None:
    """Forget the installed entry points and the plug-ins loaded (tests; a new installation)."""
    installed.cache_clear()
    for k in [k for k in _LOADED if k not in BUILTIN]:
        del _LOADED[k]
