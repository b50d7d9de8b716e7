"""The versions of closure, Python and the numerical packages, recorded in case files and summaries."""

from __future__ import annotations

import platform

__all__ = ["versions", "SOLVERS", "ARRAYS"]

#: what a campaign records: every package whose rounding or solver reaches an answer
SOLVERS = ("numpy", "scipy", "cvxpy", "clarabel", "numba")
#: what a hand-made case file records (closure.check needs only these)
ARRAYS = ("numpy", "scipy")


def versions(packages=SOLVERS, *, qhull=True) -> dict:
    """{"closure", "python", each of `packages`: its installed version or None}, and with
    `qhull` the qhull that scipy bundles (campaigns record it: the hull oracles use it)."""
    import importlib.metadata as md

    from closure import __version__

    out = {"closure": __version__, "python": platform.python_version()}
    for pkg in packages:
        try:
            out[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            out[pkg] = None
    if qhull:
        out["qhull"] = "from scipy " + str(out["scipy"])
    return out
