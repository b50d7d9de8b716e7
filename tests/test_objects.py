"""Objects and samplers: points on the surface, unit inward normals, uniform by area."""

import math

import numpy as np
import pytest
from scipy.stats import chisquare, kstest

import closure
from closure.testing.objects import Box, Cone, Cylinder, Mesh, Polygon, Sphere, load_mesh

OBJECTS = [Box(3.0), Box(1.0, 2.0, 4.0), Cone(1.0, slant=math.sqrt(10)), Cone(2.0, height=0.5),
           Cylinder(1.0, 3.0), Sphere(2.0)]


def _inside_probe(obj, pts, nrm, eps=1e-6):
    """A small step along the inward normal goes inside: distance grows, away from the surface."""
    return obj.distance(pts + eps * nrm)


@pytest.mark.parametrize("obj", OBJECTS, ids=lambda o: type(o).__name__)
def test_points_on_surface_with_unit_inward_normals(obj):
    pts, nrm, lab = obj.sample(4000, np.random.default_rng(1))
    scale = max(1.0, float(np.abs(pts).max()))
    assert obj.distance(pts).max() <= 1e-12 * scale  # on the surface, to float error
    assert np.allclose(np.linalg.norm(nrm, axis=1), 1.0, atol=1e-14)
    # a step along the normal leaves the surface by its length (except within a step of an edge);
    # that it goes inwards, not outwards, is test_inward_not_outward
    step = 1e-3 * scale
    assert np.mean(_inside_probe(obj, pts, nrm, step) > 0.5 * step) > 0.99
    assert set(np.unique(lab)) <= set(range(len(obj.surfaces)))


def test_inward_not_outward():
    # the centre of a convex object is on the inner side of every sampled tangent plane
    for obj, centre in [(Box(3.0), np.zeros(3)), (Sphere(1.0), np.zeros(3)),
                        (Cone(1.0, height=3.0), np.array([0, 0, 0.75])), (Cylinder(1.0, 2.0), np.array([0, 0, 1.0]))]:
        pts, nrm, _ = obj.sample(2000, np.random.default_rng(2))
        assert np.all(np.einsum("ij,ij->i", centre - pts, nrm) > 0)


def test_box_faces_uniform_by_area():
    box = Box(1.0, 2.0, 4.0)
    _, _, lab = box.sample(60000, np.random.default_rng(3))
    counts = np.bincount(lab, minlength=6)
    expected = box.areas() / box.areas().sum() * len(lab)
    assert chisquare(counts, expected).pvalue > 1e-3
    # and within a face: coordinates uniform
    pts, _, lab = box.sample(20000, np.random.default_rng(4))
    on = pts[lab == 0]
    assert kstest((on[:, 1] + 1.0) / 2.0, "uniform").pvalue > 1e-3


def test_cone_uniform_by_area_and_equal_convention():
    cone = Cone(1.0, slant=math.sqrt(10))
    _, _, lab = cone.sample(40000, np.random.default_rng(5))
    a = cone.areas()
    assert chisquare(np.bincount(lab, minlength=2), a / a.sum() * len(lab)).pvalue > 1e-3
    # lateral: the area below height z is proportional to 1 - (1 - z/h)^2
    pts, _, lab = cone.sample(40000, np.random.default_rng(6))
    z = pts[lab == 1, 2]
    assert kstest(1 - (1 - z / cone.height) ** 2, "uniform").pvalue > 1e-3
    # base: radius^2 uniform
    r2 = np.sum(pts[lab == 0, :2] ** 2, axis=1)
    assert kstest(r2, "uniform").pvalue > 1e-3
    _, _, lab = cone.sample(40000, np.random.default_rng(7), surface_weights="equal")
    assert chisquare(np.bincount(lab, minlength=2)).pvalue > 1e-3


def test_sphere_and_cylinder_uniform():
    pts, _, _ = Sphere(1.0).sample(20000, np.random.default_rng(8))
    assert kstest((pts[:, 2] + 1) / 2, "uniform").pvalue > 1e-3  # Archimedes: z uniform on the sphere
    cyl = Cylinder(1.0, 3.0)
    _, _, lab = cyl.sample(40000, np.random.default_rng(9))
    assert chisquare(np.bincount(lab, minlength=3), cyl.areas() / cyl.areas().sum() * len(lab)).pvalue > 1e-3


def test_polygon_by_length_and_orientation():
    sq_cw = Polygon([[0, 0], [0, 1], [3, 1], [3, 0]])  # clockwise: normals still inward
    pts, nrm, lab = sq_cw.sample(30000, np.random.default_rng(10))
    assert sq_cw.distance(pts).max() < 1e-15
    assert np.all(np.einsum("ij,ij->i", np.array([1.5, 0.5]) - pts, nrm) > 0)
    assert chisquare(np.bincount(lab, minlength=4), sq_cw.areas() / 8 * len(lab)).pvalue > 1e-3
    P, N, L = sq_cw.sample_grasps(10, np.random.default_rng(11))
    assert P.shape == (10, 3, 2) and N.shape == (10, 3, 2) and L.shape == (10, 3)
    closure.check_batch(P, N, 0.5)  # planar grasps go straight into the checker


def test_seeded_and_vectorised():
    a = Box(3.0).sample_grasps(100, np.random.default_rng(12))
    b = Box(3.0).sample_grasps(100, 12)
    for x, y in zip(a, b):
        assert np.array_equal(x, y)


def test_bad_objects():
    with pytest.raises(closure.InvalidGrasp, match="radius is -1"):
        Sphere(-1)
    with pytest.raises(closure.InvalidGrasp, match="exactly one of"):
        Cone(1.0)
    with pytest.raises(closure.InvalidGrasp, match="slant is 0.5"):
        Cone(1.0, slant=0.5)
    with pytest.raises(closure.InvalidGrasp, match="zero area"):
        Polygon([[0, 0], [1, 1], [2, 2]])
    with pytest.raises(closure.InvalidGrasp, match=r"vertices\[1\]"):
        Polygon([[0, 0], [float("nan"), 1], [2, 2]])
    with pytest.raises(closure.InvalidGrasp, match="surface_weights"):
        Box(1.0).sample(3, 0, surface_weights="faces")
    with pytest.raises(closure.InvalidGrasp, match="n is -1"):
        Box(1.0).sample(-1)


def test_meshes(tmp_path):
    trimesh = pytest.importorskip("trimesh")
    box = trimesh.creation.box(extents=(1.0, 2.0, 3.0))
    for ext in ("stl", "obj", "ply"):
        path = tmp_path / f"box.{ext}"
        box.export(path)
        m = load_mesh(path)
        pts, nrm, f = m.sample(5000, np.random.default_rng(13))
        assert m.distance(pts).max() < 1e-9
        assert np.all(np.einsum("ij,ij->i", -pts, nrm) > 0)  # inward, towards the centre
        areas = m.areas()
        counts = np.bincount(f, minlength=len(areas))
        assert chisquare(counts, areas / areas.sum() * len(f)).pvalue > 1e-3
    open_mesh = box.copy()
    open_mesh.update_faces(np.arange(len(box.faces)) != 0)
    with pytest.raises(closure.InvalidGrasp, match="not watertight"):
        Mesh(open_mesh)
    flipped = box.copy()
    flipped.invert()
    with pytest.raises(closure.InvalidGrasp, match="inside out"):
        Mesh(flipped)
    fixed = Mesh(flipped, repair=True)
    pts, nrm, _ = fixed.sample(100, 0)
    assert np.all(np.einsum("ij,ij->i", -pts, nrm) > 0)
    (tmp_path / "empty.stl").write_text("")
    with pytest.raises(closure.InvalidGrasp, match="empty.stl"):
        load_mesh(tmp_path / "empty.stl")


class _NoNetworkx:
    """Stands in for networkx, which closure does not depend on: any use fails."""

    def __getattr__(self, name):
        raise ModuleNotFoundError("No module named 'networkx'")


def test_mesh_repair_needs_no_networkx(monkeypatch):
    # trimesh's fix_winding and fill_holes use networkx, which is not a dependency:
    # repair=True on a mis-wound mesh raised ModuleNotFoundError
    trimesh = pytest.importorskip("trimesh")
    for mod in (trimesh.repair, trimesh.graph):
        monkeypatch.setattr(mod, "nx", _NoNetworkx(), raising=False)
    box = trimesh.creation.box(extents=(1.0, 2.0, 3.0))
    faces = np.array(box.faces)
    faces[[0, 3, 7]] = faces[[0, 3, 7]][:, ::-1]  # three faces wound against their neighbours
    bad = trimesh.Trimesh(box.vertices, faces, process=False)
    assert not bad.is_winding_consistent
    with pytest.raises(closure.InvalidGrasp, match="inconsistent winding: pass repair=True"):
        Mesh(bad)
    for mesh in (bad, trimesh.Trimesh(box.vertices, faces[:, ::-1], process=False)):  # and inside out
        fixed = Mesh(mesh, repair=True)
        assert fixed.mesh.is_winding_consistent and fixed.mesh.volume > 0
        pts, nrm, _ = fixed.sample(200, 0)
        assert np.all(np.einsum("ij,ij->i", -pts, nrm) > 0)  # inward, towards the centre


def test_failed_repair_does_not_say_pass_repair():
    trimesh = pytest.importorskip("trimesh")
    box = trimesh.creation.box(extents=(1.0, 2.0, 3.0))
    open_mesh = box.copy()
    open_mesh.update_faces(np.arange(len(box.faces)) != 0)
    with pytest.raises(closure.InvalidGrasp, match="not watertight") as info:
        Mesh(open_mesh, repair=True)
    assert "pass repair=True" not in str(info.value) and "does not fill holes" in str(info.value)
    with pytest.raises(closure.InvalidGrasp) as info:
        Mesh(open_mesh)
    assert "pass repair=True" not in str(info.value)  # repair would not close it either


def test_orient_refuses_a_non_orientable_surface():
    from closure.testing.objects import _orient

    # a Moebius strip of 6 triangles: no winding makes every shared edge run both ways
    n = 3
    top, bot = list(range(n)), list(range(n, 2 * n))
    faces = []
    for k in range(n):
        a, b = top[k], top[(k + 1) % n] if k < n - 1 else bot[0]
        c, d = bot[k], bot[(k + 1) % n] if k < n - 1 else top[0]
        faces += [[a, b, c], [b, d, c]]
    faces = np.array(faces)
    edges = {}
    for f, tri in enumerate(faces):
        for j in range(3):
            edges.setdefault(tuple(sorted((tri[j], tri[(j + 1) % 3]))), []).append(f)
    shared = [(e, fs) for e, fs in edges.items() if len(fs) == 2]
    adjacency = np.array([fs for _, fs in shared])
    adjacency_edges = np.array([e for e, _ in shared])
    assert _orient(faces, adjacency, adjacency_edges) is None
    # while an orientable strip (no half twist) is re-wound
    ring = np.array([[0, 1, 3], [1, 4, 3], [1, 2, 4], [2, 5, 4], [2, 0, 5], [3, 0, 5][::-1]])
    edges = {}
    for f, tri in enumerate(ring):
        for j in range(3):
            edges.setdefault(tuple(sorted((tri[j], tri[(j + 1) % 3]))), []).append(f)
    shared = [(e, fs) for e, fs in edges.items() if len(fs) == 2]
    out = _orient(ring, np.array([fs for _, fs in shared]), np.array([e for e, _ in shared]))
    assert out is not None


def test_multibody_meshes_are_rejected_unless_asked(tmp_path):
    # a convex decomposition (VHACD-style): two overlapping boxes as one mesh. A contact sampled
    # on one box's surface can lie inside the other, where no finger can touch it
    trimesh = pytest.importorskip("trimesh")
    a = trimesh.creation.box(extents=(2.0, 1.0, 1.0))
    b = trimesh.creation.box(extents=(1.0, 1.0, 2.0))
    b.apply_translation([0.5, 0.0, 0.0])
    both = trimesh.util.concatenate([a, b])
    assert both.is_watertight and both.volume > 0  # every mesh-level check passed before
    with pytest.raises(closure.InvalidGrasp, match="2 disconnected bodies.*multibody=True"):
        Mesh(both)
    path = tmp_path / "parts.stl"
    both.export(path)
    with pytest.raises(closure.InvalidGrasp, match="2 disconnected bodies"):
        load_mesh(path)
    m = load_mesh(path, multibody=True)
    assert m.bodies == 2
    pts, nrm, _ = m.sample(4000, np.random.default_rng(14))
    # the documented consequence: some contacts lie strictly inside the other body
    inside = np.all(np.abs(pts - [0.5, 0, 0]) < [0.5 - 1e-9, 0.5 - 1e-9, 1.0 - 1e-9], axis=1) | \
        np.all(np.abs(pts) < [1.0 - 1e-9, 0.5 - 1e-9, 0.5 - 1e-9], axis=1)
    assert inside.any()
    # each body must be closed and outward on its own: an inside-out part is not hidden by the total volume
    flipped = b.copy()
    flipped.invert()
    box = trimesh.creation.box(extents=(3.0, 3.0, 3.0))
    mixed = trimesh.util.concatenate([box, flipped.apply_translation([5, 0, 0])])
    assert mixed.volume > 0
    with pytest.raises(closure.InvalidGrasp, match="body 1 of 2 is wound inside out"):
        Mesh(mixed, multibody=True)
    assert Mesh(mixed, multibody=True, repair=True).bodies == 2
