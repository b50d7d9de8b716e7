"""Objects to grasp, and seeded samplers of contacts on their surfaces.

Every object samples contact points **uniformly by area** (by length for 2-D
polygons) with unit **inward** normals, vectorised, from a
``numpy.random.Generator``:

    pts, nrm, labels = obj.sample(n, rng)            # (n, d), (n, d), (n,) int surface ids
    P, N, L = obj.sample_grasps(n, rng)               # (n, 3, d), (n, 3, d), (n, 3)
    P, N, L = obj.sample_grasps(n, rng, contacts=k)   # (n, k, d), (n, k, d), (n, k)

``labels`` name the surface each point was drawn from (``obj.surfaces[label]``),
which is how configuration classes ("two contacts on one face and one on the
opposite face") are told apart. Edges and apexes have area zero, so uniform
sampling reaches them with probability zero; a point that lands on an edge in
floating point keeps the normal of the surface it was drawn from (each surface
is sampled as a closed set). The cone's apex has no normal; the lateral surface
is sampled as ``s = L sqrt(U)`` from the apex, which is never exactly 0 for
``U`` drawn in (0, 1).

``surface_weights="area"`` (the default) is uniform by area; ``"equal"`` picks
each surface with equal probability and then a uniform point on it (the second
convention reported for the paper's cone, whose own sampling is not stated).
"""

from __future__ import annotations

import math

import numpy as np

from closure.errors import InvalidGrasp, import_extra

__all__ = ["Box", "Cone", "Cylinder", "Sphere", "Polygon", "Mesh", "load_mesh"]


def _rng(rng):
    if isinstance(rng, np.random.Generator):
        return rng
    if rng is None or isinstance(rng, (int, np.integer)):
        return np.random.default_rng(rng)
    raise InvalidGrasp(f"rng is {rng!r}: give a numpy.random.Generator or an integer seed")


def _positive(name, value):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) \
            or not math.isfinite(value) or value <= 0:
        raise InvalidGrasp(f"{name} is {value!r}: give a positive finite number")
    return float(value)


def _weights(areas, surface_weights):
    """Probability of each surface: by area, or equal."""
    if surface_weights == "area":
        return areas / areas.sum()
    if surface_weights == "equal":
        return np.full(len(areas), 1.0 / len(areas))
    raise InvalidGrasp(f"surface_weights is {surface_weights!r}: choose 'area' or 'equal'")


def _count(n):
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
        raise InvalidGrasp(f"n is {n!r}: give a non-negative integer")
    return int(n)


#: the contact counts a grasp may have (`closure.contact.as_grasp`'s range)
MIN_CONTACTS, MAX_CONTACTS = 2, 16


def _contacts(k):
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or not MIN_CONTACTS <= k <= MAX_CONTACTS:
        raise InvalidGrasp(f"contacts is {k!r}: give an integer from {MIN_CONTACTS} to {MAX_CONTACTS}")
    return int(k)


def _segment_distance(q, a, b):
    """Distance of 2-D points q (..., 2) to the segment from a to b."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    e = b - a
    t = np.clip(((q - a) @ e) / (e @ e), 0, 1)
    return np.linalg.norm(q - (a + t[..., None] * e), axis=-1)


def _profile_distance(pts, segments):
    """Distance to a surface of revolution about z, given its profile segments in (rho, z)."""
    pts = np.asarray(pts, dtype=float)
    q = np.stack([np.hypot(pts[..., 0], pts[..., 1]), pts[..., 2]], axis=-1)
    return np.minimum.reduce([_segment_distance(q, a, b) for a, b in segments])


class _Object:
    """Shared sampling: pick surfaces, then points on them."""

    surfaces: tuple = ()
    dim = 3

    def areas(self) -> np.ndarray:
        """Area (length in 2-D) of each surface, in the order of ``surfaces``."""
        raise NotImplementedError

    def _on(self, k, m, rng):
        """m uniform points on surface k and their inward unit normals."""
        raise NotImplementedError

    def sample(self, n, rng=None, *, surface_weights="area"):
        n, rng = _count(n), _rng(rng)
        a = self.areas()
        labels = rng.choice(len(a), size=n, p=_weights(a, surface_weights))
        pts = np.empty((n, self.dim))
        nrm = np.empty((n, self.dim))
        for k in range(len(a)):
            idx = np.flatnonzero(labels == k)
            if len(idx):
                pts[idx], nrm[idx] = self._on(k, len(idx), rng)
        return pts, nrm, labels

    def sample_grasps(self, n, rng=None, *, surface_weights="area", contacts=3):
        """n grasps of k = `contacts` independent contacts (2 to 16; triples by default): (n, k, d)
        points and normals, (n, k) labels. The k n contacts are one `sample` call, so grasps of k
        contacts are the same stream of points cut k at a time."""
        n, k = _count(n), _contacts(contacts)
        pts, nrm, lab = self.sample(k * n, rng, surface_weights=surface_weights)
        return pts.reshape(n, k, self.dim), nrm.reshape(n, k, self.dim), lab.reshape(n, k)

    def distance(self, pts) -> np.ndarray:
        """Unsigned distance of points to the surface (for tests and checks)."""
        raise NotImplementedError


class Box(_Object):
    """Axis-aligned box centred at the origin; ``Box(3)`` is the paper's cube.

    Surfaces 0..5 are the faces x = +a, x = -a, y = +b, y = -b, z = +c, z = -c
    (inward normals -x, +x, ...).
    """

    surfaces = ("+x", "-x", "+y", "-y", "+z", "-z")

    def __init__(self, sx, sy=None, sz=None):
        sx = _positive("sx", sx)
        self.size = np.array([sx, _positive("sy", sy) if sy is not None else sx,
                              _positive("sz", sz) if sz is not None else sx])

    def areas(self):
        x, y, z = self.size
        return np.repeat([y * z, x * z, x * y], 2)

    def _on(self, k, m, rng):
        axis, sign = k // 2, 1.0 if k % 2 == 0 else -1.0
        h = self.size / 2
        pts = rng.uniform(-h, h, size=(m, 3))
        pts[:, axis] = sign * h[axis]
        nrm = np.zeros((m, 3))
        nrm[:, axis] = -sign
        return pts, nrm

    def distance(self, pts):
        q = np.abs(pts) - self.size / 2
        outside = np.linalg.norm(np.maximum(q, 0), axis=-1)
        return np.where(outside > 0, outside, -np.max(q, axis=-1))


class Cone(_Object):
    """Right circular cone: base disc of radius ``radius`` at z = 0, apex at z = height.

    Give ``height`` or ``slant`` (the generatrix, apex to base rim). Surfaces:
    0 base (inward normal +z), 1 lateral.
    """

    surfaces = ("base", "lateral")

    def __init__(self, radius, *, height=None, slant=None):
        self.radius = _positive("radius", radius)
        if (height is None) == (slant is None):
            raise InvalidGrasp("Cone needs exactly one of height= or slant=")
        if slant is not None:
            slant = _positive("slant", slant)
            if slant <= self.radius:
                raise InvalidGrasp(f"slant is {slant!r}: it must exceed the radius {self.radius!r}")
            height = math.sqrt(slant * slant - self.radius * self.radius)
        self.height = _positive("height", height)
        self.slant = math.hypot(self.radius, self.height)

    def areas(self):
        return np.array([math.pi * self.radius ** 2, math.pi * self.radius * self.slant])

    def _on(self, k, m, rng):
        th = rng.uniform(0, 2 * math.pi, m)
        R, Hh, L = self.radius, self.height, self.slant
        if k == 0:
            r = R * np.sqrt(rng.uniform(0, 1, m))
            pts = np.c_[r * np.cos(th), r * np.sin(th), np.zeros(m)]
            return pts, np.tile([0.0, 0.0, 1.0], (m, 1))
        t = np.sqrt(rng.uniform(0, 1, m))  # distance from the apex / L: density proportional to t
        r = R * t
        pts = np.c_[r * np.cos(th), r * np.sin(th), Hh * (1 - t)]
        nrm = -np.c_[Hh * np.cos(th), Hh * np.sin(th), np.full(m, R)] / L
        return pts, nrm

    def distance(self, pts):
        R, Hh = self.radius, self.height
        return _profile_distance(pts, [((0, 0), (R, 0)), ((R, 0), (0, Hh))])


class Cylinder(_Object):
    """Cylinder of radius ``radius`` about the z axis, z in [0, height].
    Surfaces: 0 bottom (inward +z), 1 top (inward -z), 2 lateral."""

    surfaces = ("bottom", "top", "lateral")

    def __init__(self, radius, height):
        self.radius, self.height = _positive("radius", radius), _positive("height", height)

    def areas(self):
        R, Hh = self.radius, self.height
        return np.array([math.pi * R * R, math.pi * R * R, 2 * math.pi * R * Hh])

    def _on(self, k, m, rng):
        th = rng.uniform(0, 2 * math.pi, m)
        R, Hh = self.radius, self.height
        if k < 2:
            r = R * np.sqrt(rng.uniform(0, 1, m))
            pts = np.c_[r * np.cos(th), r * np.sin(th), np.full(m, 0.0 if k == 0 else Hh)]
            return pts, np.tile([0.0, 0.0, 1.0 if k == 0 else -1.0], (m, 1))
        pts = np.c_[R * np.cos(th), R * np.sin(th), rng.uniform(0, Hh, m)]
        return pts, -np.c_[np.cos(th), np.sin(th), np.zeros(m)]

    def distance(self, pts):
        R, Hh = self.radius, self.height
        return _profile_distance(pts, [((0, 0), (R, 0)), ((R, 0), (R, Hh)), ((R, Hh), (0, Hh))])


class Sphere(_Object):
    """Sphere of radius ``radius`` at the origin; one surface."""

    surfaces = ("sphere",)

    def __init__(self, radius):
        self.radius = _positive("radius", radius)

    def areas(self):
        return np.array([4 * math.pi * self.radius ** 2])

    def _on(self, k, m, rng):
        g = rng.standard_normal((m, 3))
        u = g / np.linalg.norm(g, axis=1, keepdims=True)  # isotropic: uniform on the sphere
        return self.radius * u, -u

    def distance(self, pts):
        return np.abs(np.linalg.norm(pts, axis=-1) - self.radius)


class Polygon(_Object):
    """Simple 2-D polygon from its vertices (either orientation); surfaces are its edges.

    Points are uniform by length; the inward normal of an edge is its
    direction turned towards the interior (left for counter-clockwise order).
    """

    dim = 2

    def __init__(self, vertices):
        try:
            V = np.asarray(vertices, dtype=float)
        except (TypeError, ValueError):
            raise InvalidGrasp(f"vertices is {vertices!r}: give an (m, 2) array of numbers") from None
        if V.ndim != 2 or V.shape[1] != 2 or len(V) < 3:
            raise InvalidGrasp(f"vertices has shape {V.shape}: give at least 3 points in the plane, shape (m, 2)")
        if not np.isfinite(V).all():
            k = int(np.flatnonzero(~np.isfinite(V).all(axis=1))[0])
            raise InvalidGrasp(f"vertices[{k}] is {V[k].tolist()}: coordinates must be finite")
        E = np.roll(V, -1, axis=0) - V
        lengths = np.hypot(E[:, 0], E[:, 1])
        if (lengths == 0).any():
            k = int(np.flatnonzero(lengths == 0)[0])
            raise InvalidGrasp(f"vertices[{k}] repeats the next vertex: edges must have positive length")
        area2 = float(np.sum(V[:, 0] * np.roll(V[:, 1], -1) - np.roll(V[:, 0], -1) * V[:, 1]))
        if area2 == 0:
            raise InvalidGrasp("vertices enclose zero area: give a simple polygon")
        if area2 < 0:  # clockwise: reverse, so the interior is on the left of every edge
            V = V[::-1].copy()
            E = np.roll(V, -1, axis=0) - V
            lengths = np.hypot(E[:, 0], E[:, 1])
        self.vertices, self._E, self._len = V, E, lengths
        self.surfaces = tuple(f"edge {k}" for k in range(len(V)))

    def areas(self):
        return self._len.copy()

    def _on(self, k, m, rng):
        t = rng.uniform(0, 1, m)[:, None]
        pts = self.vertices[k] + t * self._E[k]
        nrm = np.array([-self._E[k, 1], self._E[k, 0]]) / self._len[k]
        return pts, np.tile(nrm, (m, 1))

    def distance(self, pts):
        V = self.vertices
        return np.minimum.reduce([_segment_distance(np.asarray(pts, dtype=float), V[k], V[(k + 1) % len(V)])
                                  for k in range(len(V))])


def _face_components(nf, adjacency):
    """Label of the connected body of each of nf faces (faces joined when they share an edge)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    a = np.asarray(adjacency, dtype=np.int64).reshape(-1, 2)
    g = coo_matrix((np.ones(len(a)), (a[:, 0], a[:, 1])), shape=(nf, nf))
    return connected_components(g, directed=False)


def _runs_forward(faces, which, edges):
    """Whether face faces[which[k]] traverses its edge edges[k] from edges[k, 0] to edges[k, 1]."""
    f = faces[which]
    nxt = np.roll(f, -1, axis=1)
    return ((f == edges[:, :1]) & (nxt == edges[:, 1:])).any(axis=1)


def _orient(faces, adjacency, adjacency_edges):
    """Faces re-wound so every two faces sharing an edge run it in opposite directions.

    Breadth-first over the faces (scipy, not networkx): a face is flipped
    relative to its parent when the two run their shared edge the same way.
    None if no choice works (a non-orientable surface, or an edge shared by
    more than two faces).
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import breadth_first_order

    faces = np.array(faces, dtype=np.int64)
    adj = np.asarray(adjacency, dtype=np.int64).reshape(-1, 2)
    edges = np.asarray(adjacency_edges, dtype=np.int64).reshape(-1, 2)
    nf = len(faces)
    same = _runs_forward(faces, adj[:, 0], edges) == _runs_forward(faces, adj[:, 1], edges)
    rel = {}
    for (x, y), s in zip(adj.tolist(), same.tolist()):
        rel[(x, y)] = rel[(y, x)] = s
    g = coo_matrix((np.ones(len(adj)), (adj[:, 0], adj[:, 1])), shape=(nf, nf)).tocsr()
    flip = np.zeros(nf, dtype=bool)
    done = np.zeros(nf, dtype=bool)
    for root in range(nf):
        if done[root]:
            continue
        order, pred = breadth_first_order(g, root, directed=False)
        done[order] = True
        for node in order[1:].tolist():
            parent = int(pred[node])
            flip[node] = flip[parent] ^ rel[(parent, node)]
    if np.any((flip[adj[:, 0]] ^ flip[adj[:, 1]]) != same):
        return None
    faces[flip] = faces[flip][:, ::-1]
    return faces


def _body_volumes(triangles, labels, count):
    """Signed volume of each body: sum of det(v0, v1, v2) / 6 over its triangles."""
    t = np.asarray(triangles, dtype=float)
    det = np.einsum("ij,ij->i", t[:, 0], np.cross(t[:, 1], t[:, 2])) / 6.0
    return np.bincount(labels, weights=det, minlength=count)


class Mesh(_Object):
    """A closed triangle mesh (a ``trimesh.Trimesh``); surfaces are its triangles.

    The mesh must be watertight with consistent winding and positive volume,
    so "inward" is defined, and one connected body. A mesh of several
    disconnected bodies (a convex decomposition such as VHACD's, or parts
    exported together) is rejected: where bodies overlap, a point sampled
    on one body's surface can lie inside another, where no finger can touch
    it, and its normal is not the object's. ``multibody=True`` accepts it
    anyway, each body checked closed and positively wound on its own, and
    samples every body's whole surface: the bodies are treated as one rigid
    object and contacts inside another body are *not* removed (right for
    disjoint rigidly joined parts; for overlapping ones, drop such contacts
    yourself, e.g. with ``trimesh``'s ``contains``).

    ``repair=True`` first merges duplicate vertices, re-winds the faces
    consistently and turns inside-out bodies outward, then checks again; it
    does not fill holes (an open mesh has no unique closing). Without it, a
    bad mesh is rejected with InvalidGrasp saying what is wrong.
    """

    def __init__(self, mesh, *, repair=False, multibody=False):
        trimesh = import_extra("trimesh", "Mesh")

        if not isinstance(mesh, trimesh.Trimesh):
            raise InvalidGrasp(f"mesh is a {type(mesh).__name__}: give a trimesh.Trimesh (or use load_mesh)")
        if len(mesh.faces) == 0:
            raise InvalidGrasp("mesh has no faces")
        if not isinstance(repair, bool) or not isinstance(multibody, bool):
            raise InvalidGrasp(f"repair is {repair!r}, multibody is {multibody!r}: give True or False")
        if repair:
            mesh = mesh.copy()
            mesh.merge_vertices()
        if not mesh.is_watertight:
            raise InvalidGrasp("mesh is not watertight (it has open edges, or edges shared by more than two faces), "
                               "so inward is undefined: close it in a mesh editor"
                               + (" (repair=True merged duplicate vertices; it does not fill holes)" if repair else ""))
        nbodies, labels = _face_components(len(mesh.faces), mesh.face_adjacency)
        if nbodies > 1 and not multibody:
            sizes = np.bincount(labels, minlength=nbodies)
            raise InvalidGrasp(
                f"mesh has {nbodies} disconnected bodies (faces per body: {', '.join(map(str, sizes[:8]))}"
                f"{', ...' if nbodies > 8 else ''}): a contact sampled on one body can lie inside another, "
                "so sampled grasps would be wrong; give one closed body (e.g. a boolean union of the parts), "
                "or pass multibody=True to sample every body's surface as one rigid object, contacts inside "
                "other bodies included")
        if repair and not mesh.is_winding_consistent:
            faces = _orient(mesh.faces, mesh.face_adjacency, mesh.face_adjacency_edges)
            if faces is None:
                raise InvalidGrasp("mesh winding cannot be made consistent (repair=True tried): the surface is "
                                   "not orientable, so inward is undefined")
            mesh.faces = faces
        if not mesh.is_winding_consistent:
            raise InvalidGrasp("mesh has inconsistent winding: " + (
                "repair=True could not re-wind it consistently" if repair else "pass repair=True to re-wind it"))
        vol = _body_volumes(mesh.triangles, labels, nbodies)
        if repair and (vol < 0).any():
            faces = np.array(mesh.faces)
            inside_out = (vol < 0)[labels]
            faces[inside_out] = faces[inside_out][:, ::-1]
            mesh.faces = faces
            vol = _body_volumes(mesh.triangles, labels, nbodies)
        if not (vol > 0).all():
            k = int(np.flatnonzero(~(vol > 0))[0])
            which = f"body {k} of {nbodies}" if nbodies > 1 else "mesh"
            hint = "pass repair=True to turn it outward" if not repair else "its volume is zero (a flat body)"
            raise InvalidGrasp(f"{which} is wound inside out or flat (volume {float(vol[k]):.3g}): {hint}")
        self.mesh = mesh
        self.bodies = int(nbodies)
        self._areas = np.asarray(mesh.area_faces, dtype=float)
        if not (self._areas > 0).any():
            raise InvalidGrasp("mesh has zero surface area")
        self.surfaces = tuple(range(len(mesh.faces)))

    def areas(self):
        return self._areas.copy()

    def sample(self, n, rng=None, *, surface_weights="area"):
        # one vectorised draw for all faces (a per-face loop would be slow on big meshes)
        n, rng = _count(n), _rng(rng)
        p = _weights(self._areas, surface_weights)
        f = rng.choice(len(p), size=n, p=p)
        tri = self.mesh.triangles[f]
        u, v = rng.uniform(0, 1, (2, n))
        flip = u + v > 1  # fold the unit square onto the triangle: uniform by area
        u, v = np.where(flip, 1 - u, u), np.where(flip, 1 - v, v)
        pts = tri[:, 0] + u[:, None] * (tri[:, 1] - tri[:, 0]) + v[:, None] * (tri[:, 2] - tri[:, 0])
        return pts, -np.asarray(self.mesh.face_normals[f], dtype=float), f

    def distance(self, pts):
        import trimesh

        _, d, _ = trimesh.proximity.closest_point(self.mesh, np.asarray(pts, dtype=float).reshape(-1, 3))
        return d.reshape(np.shape(pts)[:-1])


#: the formats load_mesh reads (by the file name's extension); archives, glTF (which reads other
#: files by URI) and the rest of trimesh's loaders are refused
MESH_TYPES = ("stl", "obj", "ply")
#: the largest mesh file read (a 5-million-triangle binary STL is 250 MB)
MAX_MESH_BYTES = 256 << 20


def load_mesh(path, *, repair=False, multibody=False) -> Mesh:
    """Load an STL, OBJ or PLY file (by its extension; nothing else) of at most MAX_MESH_BYTES as a
    `Mesh` (see Mesh for repair and multibody). The file is read whole first and parsed from memory:
    an OBJ's material and texture files are never opened."""
    import io
    import os

    trimesh = import_extra("trimesh", "load_mesh")

    name = os.fspath(path)
    ext = os.path.splitext(name)[1].lower().lstrip(".")
    if ext not in MESH_TYPES:
        raise InvalidGrasp(f"path {name!r} is not an .stl, .obj or .ply file: load_mesh reads only those "
                           "(convert other formats, archives and glTF first)")
    from closure.testing.case import read_bytes

    # bounded, regular files only: a FIFO or device is refused before it is read (FileError is
    # an InvalidGrasp)
    data = read_bytes(name, what="mesh file", max_bytes=MAX_MESH_BYTES,
                      too_big=f"simplify the mesh (load_mesh reads no more than {MAX_MESH_BYTES} bytes)")
    kw = {"skip_materials": True} if ext == "obj" else {}
    try:
        m = trimesh.load(io.BytesIO(data), file_type=ext, force="mesh", **kw)
    except Exception as exc:  # trimesh raises many kinds for unreadable files
        raise InvalidGrasp(f"path {name!r} could not be read as a mesh: {exc}") from None
    if not isinstance(m, trimesh.Trimesh) or len(m.faces) == 0:
        raise InvalidGrasp(f"path {name!r} holds no triangles")
    return Mesh(m, repair=repair, multibody=multibody)
