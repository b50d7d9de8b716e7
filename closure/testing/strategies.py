"""Hypothesis strategies for the generator families of `closure.testing.generators`.

The same family code as the campaigns, driven by hypothesis draws, so a
failing property shrinks to a small exact grasp (small integers, dyadic
coordinates, the identity motion). Needs hypothesis (the ``test`` extra).

    from closure.testing.strategies import grasps
    @given(grasps("marginal-2d"))
    def test_mine(g):
        points, normals, mu = g
"""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from closure.testing.generators import FAMILIES

__all__ = ["grasps", "families"]


class _HypDraw:
    def __init__(self, draw):
        self._draw = draw

    def integer(self, lo, hi):
        return self._draw(st.integers(lo, hi))

    def choice(self, seq):
        return self._draw(st.sampled_from(list(seq)))

    def normal(self, shape):
        # "random" coordinates as small dyadic numbers: they shrink to 0 and stay exact
        a = np.array([self._draw(st.integers(-64, 64)) / 16.0 for _ in range(int(np.prod(shape)))]).reshape(shape)
        if a.ndim == 2:
            a[~a.any(axis=1), 0] = 1.0  # a zero normal would be invalid input, not a case
        return a

    def seed(self):
        return self._draw(st.integers(0, 2 ** 32 - 1))


def families(dim=None):
    """Names of the families (of one dimension, if given)."""
    return [n for n, f in FAMILIES.items() if dim is None or f.dim == dim]


@st.composite
def grasps(draw, family=None, dim=None):
    """(points (3, d), normals (3, d), mu (3,)) from one family (or any family of dimension dim)."""
    name = family or draw(st.sampled_from(families(dim)))
    P, N, M = FAMILIES[name].make(_HypDraw(draw))
    return (np.asarray(P, dtype=np.float64), np.asarray(N, dtype=np.float64),
            np.broadcast_to(np.asarray(M, dtype=np.float64), (3,)).copy())
