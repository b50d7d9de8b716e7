"""Exact, shrinkable grasps for property tests.

Coordinates are small integers divided by 4 (dyadic), normals small integer
vectors, friction coefficients exact binary fractions: every rigid motion
by a signed permutation, every dyadic translation and every scaling by a
power of two below is exact in floats, so verdicts must be equal.
"""

import itertools

import numpy as np
from hypothesis import strategies as st

COORD = st.integers(-24, 24).map(lambda k: k / 4)
MUS = st.sampled_from([0.0, 0.25, 0.5, 1.0, 1.5])


def vec(d, elem):
    return st.lists(elem, min_size=d, max_size=d)


def normal(d):
    return vec(d, st.integers(-4, 4)).filter(any).map(lambda v: [float(x) for x in v])


@st.composite
def grasps(draw, d=None, collinear=False):
    d = draw(st.sampled_from([2, 3])) if d is None else d
    if collinear:
        base = draw(vec(d, COORD))
        direction = draw(vec(d, st.integers(-3, 3)))
        ts = draw(st.lists(st.integers(-4, 4), min_size=3, max_size=3))
        points = [[b + t * x for b, x in zip(base, direction)] for t in ts]
    else:
        points = draw(st.lists(vec(d, COORD), min_size=3, max_size=3))
    normals = draw(st.lists(normal(d), min_size=3, max_size=3))
    mu = draw(st.one_of(MUS, st.lists(MUS, min_size=3, max_size=3)))
    return np.array(points, dtype=float), np.array(normals, dtype=float), mu


def signed_permutations(d):
    out = []
    for perm in itertools.permutations(range(d)):
        for signs in itertools.product([1.0, -1.0], repeat=d):
            R = np.zeros((d, d))
            for i, (p, s) in enumerate(zip(perm, signs)):
                R[i, p] = s
            out.append(R)
    return out


ROTATIONS = {2: signed_permutations(2), 3: signed_permutations(3)}
