"""Independent cross-checks of closure (design section 6).

Each oracle takes ``(points, normals, mu, **settings)`` like
``closure.check``, validates input the same way (closure.InvalidGrasp) and
returns a ``closure.Result`` whose verdict may be UNKNOWN (inside the
oracle's tolerance band, with the reason), whose ``details`` hold the raw
numbers (margins, statuses, iterations, facet offsets) and whose
``settings`` record every option and tolerance used.
"""

from functools import partial

from . import hull, lp, peers, socp

__all__ = ["available", "get", "hull", "socp", "lp", "peers"]

_ORACLES = {
    "hull-inner": partial(hull.check, approximation="inner"),
    "hull-outer": partial(hull.check, approximation="outer"),
    "socp": partial(socp.check, path="direct"),
    "socp-cvxpy": partial(socp.check, path="cvxpy"),
    "lp": lp.check,
    "graspit": peers.graspit,
    "dexnet": peers.dexnet,
}

#: oracles that only answer "force closure or not"
BINARY = ("graspit", "dexnet")


def available() -> list[str]:
    """Names of the oracles, for the harness."""
    return list(_ORACLES)


def get(name: str):
    """The oracle called `name` (see available())."""
    from closure.verdict import InvalidGrasp

    try:
        return _ORACLES[name]
    except KeyError:
        raise InvalidGrasp(f"oracle is {name!r}: choose one of {', '.join(_ORACLES)}") from None
