"""Hypothesis strategies for the generator families of `closure.testing.generators`.

The same family code as the campaigns, driven by hypothesis draws, so a
failing property shrinks to a small exact grasp (small integers, dyadic
coordinates, the identity motion). Needs hypothesis (the ``test`` extra).

    from closure.testing.strategies import grasps, contact_grasps
    @given(grasps("marginal-2d"))
    def test_mine(g):
        points, normals, mu = g            # (k, d), (k, d), (k,): k = the family's contacts

    @given(contact_grasps(contacts=(2, 4, 5, 6), dim=2))   # any k of those, exact and shrinkable
"""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from closure.testing.generators import FAMILIES

__all__ = ["grasps", "families", "contact_grasps", "extra_contacts", "MU_CHOICES"]

#: friction coefficients of `contact_grasps`: dyadic, so cone boundaries are exact
MU_CHOICES = (0.0, 0.25, 0.5, 1.0, 1.25)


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


def _counts(contacts):
    return None if contacts is None else ({int(contacts)} if np.ndim(contacts) == 0 else {int(c) for c in contacts})


def families(dim=None, contacts=3):
    """Names of the families (of one dimension, if given) whose cases have `contacts` contacts (an
    int or a collection; None: any). The default is the three-contact families, as before k-contact
    families existed."""
    want = _counts(contacts)
    return [n for n, f in FAMILIES.items()
            if (dim is None or f.dim == dim) and (want is None or f.contacts in want)]


@st.composite
def grasps(draw, family=None, dim=None, contacts=3):
    """(points (k, d), normals (k, d), mu (k,)) from one family (or any family of dimension dim and
    `contacts` contacts, three by default)."""
    name = family or draw(st.sampled_from(families(dim, contacts)))
    k = FAMILIES[name].contacts
    P, N, M = FAMILIES[name].make(_HypDraw(draw))
    return (np.asarray(P, dtype=np.float64), np.asarray(N, dtype=np.float64),
            np.broadcast_to(np.asarray(M, dtype=np.float64), (k,)).copy())


def _rows(draw, k, d, lo, hi, den, nonzero=False):
    out = []
    for _ in range(k):
        row = [draw(st.integers(lo, hi)) / den for _ in range(d)]
        if nonzero and not any(row):
            row[0] = 1.0  # a zero normal is invalid input, not a case (shrinks to (1, 0, ...))
        out.append(row)
    return np.array(out, dtype=np.float64).reshape(k, d)


@st.composite
def contact_grasps(draw, contacts=(2, 3, 4, 5, 6), dim=None, mu=MU_CHOICES):
    """Exact k-contact grasps: k drawn from `contacts`, d from `dim` (2 or 3; None: either), points on
    the grid of quarters in [-4, 4], normals small nonzero integer vectors, one mu from `mu` or one
    per contact. Every value is a small dyadic float, so exactly degenerate grasps (parallel normals,
    coincident points, marginal cones) are drawn often and shrink to smaller ones of the same kind."""
    k = draw(st.sampled_from(sorted(_counts(contacts))))
    d = draw(st.sampled_from([2, 3])) if dim is None else int(dim)
    P = _rows(draw, k, d, -16, 16, 4.0)
    N = _rows(draw, k, d, -3, 3, 1.0, nonzero=True)
    if draw(st.booleans()):
        M = np.array([draw(st.sampled_from(list(mu))) for _ in range(k)], dtype=np.float64)
    else:
        M = np.full(k, draw(st.sampled_from(list(mu))), dtype=np.float64)
    return P, N, M


@st.composite
def extra_contacts(draw, grasp, extra=1, mu=MU_CHOICES):
    """`grasp` (points, normals, mu) with `extra` more contacts appended (the same kind of values as
    `contact_grasps`): for properties such as "adding a contact never loses force closure"."""
    P, N, M = (np.asarray(a, dtype=np.float64) for a in grasp)
    k, d = P.shape
    M = np.broadcast_to(M, (k,))
    P2 = _rows(draw, extra, d, -16, 16, 4.0)
    N2 = _rows(draw, extra, d, -3, 3, 1.0, nonzero=True)
    M2 = np.array([draw(st.sampled_from(list(mu))) for _ in range(extra)], dtype=np.float64)
    return np.vstack([P, P2]), np.vstack([N, N2]), np.concatenate([M, M2])
