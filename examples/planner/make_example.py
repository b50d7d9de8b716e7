"""Write examples/planner/grasps.npz: what a naive grasp planner hands to an auditor.

The planner samples three contacts at the centroids of a coarse mesh's triangles (a box and a
cylinder, both from trimesh), with the triangles' inward normals and a friction coefficient per
grasp (0.2 to 0.8 in steps of 0.05: the planner tries several finger pads), and calls a grasp
force closure when the origin is inside or on the convex hull of the wrenches of an inscribed
8-edge pyramid per contact (torques about the object's centre), to within 1e-9. It also records
that hull's epsilon quality (the smallest facet offset, negative when the origin is outside) as
`score`. Both tests are the linearised textbook ones, and both are wrong in known ways: contacts
at triangle centroids are often exactly opposite each other, which makes exact equilibria that
the on-hull rule calls force closure, and the inscribed pyramid misses force closure near the
boundary.

    python examples/planner/make_example.py            # writes examples/planner/grasps.npz
    closure audit examples/planner/grasps.npz --out audit-out

Deterministic: seed 0; numpy and qhull only (the claims are the planner's, not closure's).
"""

from __future__ import annotations

import os
import sys

import numpy as np
from scipy.spatial import ConvexHull, QhullError

N = 2000
MUS = np.round(np.arange(0.2, 0.8001, 0.05), 2)
EDGES = 8
ON_HULL = 1e-9


def meshes():
    import trimesh

    box = trimesh.creation.box(extents=(4.0, 2.0, 1.0)).subdivide()
    cyl = trimesh.creation.cylinder(radius=1.0, height=3.0, sections=8)
    return {"box": box, "cylinder": cyl}


def pyramid_wrenches(P, Nn, mu, centre):
    """(3 * EDGES, 6) wrenches of an inscribed EDGES-edge pyramid per contact."""
    rows = []
    for p, n in zip(P, Nn):
        n = n / np.linalg.norm(n)
        a = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
        a /= np.linalg.norm(a)
        b = np.cross(n, a)
        for k in range(EDGES):
            t = 2 * np.pi * k / EDGES
            f = n + mu * (np.cos(t) * a + np.sin(t) * b)
            rows.append(np.r_[f, np.cross(p - centre, f)])
    return np.array(rows)


def planner_claim(P, Nn, mu, centre):
    W = pyramid_wrenches(P, Nn, mu, centre)
    try:
        hull = ConvexHull(W)
    except QhullError:  # a flat wrench set: the planner's qhull call fails; it says "no"
        return False, -1.0
    offsets = hull.equations[:, -1]  # facet a.x + b <= 0 inside: the origin's offset is b
    score = float(-offsets.max())
    return score >= -ON_HULL, score


def main(out=None):
    rng = np.random.default_rng(0)
    out = out or os.path.join(os.path.dirname(os.path.abspath(__file__)), "grasps.npz")
    P = np.empty((N, 3, 3))
    Nn = np.empty((N, 3, 3))
    claimed = np.empty(N, dtype=bool)
    score = np.empty(N)
    mu = rng.choice(MUS, size=N)
    ids = []
    objs = meshes()
    names = sorted(objs)
    for i in range(N):
        name = names[i % len(names)]
        m = objs[name]
        faces = rng.choice(len(m.faces), size=3, replace=False)
        P[i] = m.triangles_center[faces]
        Nn[i] = -m.face_normals[faces]  # inward: the direction a finger pushes
        claimed[i], score[i] = planner_claim(P[i], Nn[i], mu[i], m.center_mass)
        ids.append(f"{name}-{i:04d}")
    np.savez(out, points=P, normals=Nn, mu=mu, claimed=claimed, score=score,
             ids=np.array(ids))
    return out


if __name__ == "__main__":
    print(main(sys.argv[1] if len(sys.argv) > 1 else None))
