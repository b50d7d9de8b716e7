"""Figures (matplotlib, PNG): grasps drawn on their objects, and planar grasps
with their double-side friction cones.

* `grasp_figure(P, N, mu, obj=None)`: one grasp, 2-D or 3-D;
* `class_figures(obj, P, N, mu, classes, codes, out_dir, stem)`: for each
  configuration class, a figure of (up to four) force-closure grasps of it;
* in 2-D the shaded region is where the three double-side cones overlap:
  the only places where the three lines of action can meet (evaluated on a
  grid, so its edges are drawn to the grid's resolution).

Normals are drawn inward (the direction the finger pushes), friction cones
as their boundary lines.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["grasp_figure", "class_figures", "save"]


def _plt():
    from closure.errors import import_extra

    matplotlib = import_extra("matplotlib", "plotting")

    matplotlib.use("Agg")  # files only: no display needed
    import matplotlib.pyplot as plt

    return plt


def _unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def _draw_object(ax, obj):
    from closure.testing.objects import Box, Cone, Cylinder, Sphere

    grey = dict(color="0.55", lw=0.8)
    if isinstance(obj, Box):
        h = obj.size / 2
        for a in range(3):
            b, c = [t for t in range(3) if t != a]
            for sb in (-1, 1):
                for sc in (-1, 1):
                    p, q = np.zeros(3), np.zeros(3)
                    p[a], q[a] = -h[a], h[a]
                    p[b] = q[b] = sb * h[b]
                    p[c] = q[c] = sc * h[c]
                    ax.plot(*np.c_[p, q], **grey)
    elif isinstance(obj, (Cone, Cylinder)):
        th = np.linspace(0, 2 * math.pi, 73)
        R, H = obj.radius, obj.height
        ax.plot(R * np.cos(th), R * np.sin(th), 0 * th, **grey)
        if isinstance(obj, Cylinder):
            ax.plot(R * np.cos(th), R * np.sin(th), H + 0 * th, **grey)
        for t in th[::6]:
            top = (0.0, 0.0) if isinstance(obj, Cone) else (R * math.cos(t), R * math.sin(t))
            ax.plot([R * math.cos(t), top[0]], [R * math.sin(t), top[1]], [0, H], **grey)
    elif isinstance(obj, Sphere):
        u, v = np.mgrid[0:2 * np.pi:25j, 0:np.pi:13j]
        ax.plot_wireframe(obj.radius * np.cos(u) * np.sin(v), obj.radius * np.sin(u) * np.sin(v),
                          obj.radius * np.cos(v), **grey)


def _cone_lines_3d(c, n, mu, length, k=12):
    """Boundary generators of the friction cone at c (inward axis n), as segments."""
    n = _unit(n)
    a = np.cross(n, [1.0, 0, 0] if abs(n[0]) < 0.9 else [0, 1.0, 0])
    a = _unit(a)
    b = np.cross(n, a)
    out = []
    for t in np.linspace(0, 2 * math.pi, k, endpoint=False):
        d = _unit(n + mu * (math.cos(t) * a + math.sin(t) * b))
        out.append(np.c_[c - 0.0 * d, c + length * d])
    return out


def _grasp_3d(ax, P, N, mu, scale):
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    P, N = np.asarray(P, float), np.asarray(N, float)
    mu = np.broadcast_to(np.asarray(mu, float), (3,))
    ax.add_collection3d(Poly3DCollection([P], alpha=0.25, facecolor="tab:orange", edgecolor="tab:orange"))
    for i in range(3):
        ax.scatter(*P[i], color="tab:red", s=20)
        d = _unit(N[i]) * scale
        ax.quiver(*P[i], *d, color="tab:blue", arrow_length_ratio=0.2, lw=1.2)
        for seg in _cone_lines_3d(P[i], N[i], mu[i], 0.8 * scale):
            ax.plot(*seg, color="tab:blue", lw=0.4, alpha=0.6)


def _grasp_2d(ax, P, N, mu):
    P, N = np.asarray(P, float), np.asarray(N, float)
    mu = np.broadcast_to(np.asarray(mu, float), (3,))
    span = max(np.ptp(P, axis=0).max(), 1e-9)
    lo, hi = P.min(axis=0) - 1.5 * span, P.max(axis=0) + 1.5 * span
    X, Y = np.meshgrid(np.linspace(lo[0], hi[0], 500), np.linspace(lo[1], hi[1], 500))
    inside = np.ones_like(X, dtype=bool)
    for i in range(3):
        n = _unit(N[i])
        dx, dy = X - P[i, 0], Y - P[i, 1]
        along = dx * n[0] + dy * n[1]
        inside &= along * along * (1 + mu[i] ** 2) >= dx * dx + dy * dy  # in the double-side cone
    ax.contourf(X, Y, inside.astype(float), levels=[0.5, 1.5], colors=["tab:green"], alpha=0.3)
    L = 3 * span
    for i in range(3):
        n = _unit(N[i])
        half = math.atan(mu[i])
        for s in (-1, 1):  # double side: both nappes
            for e in (-half, half):
                d = s * np.array([n[0] * math.cos(e) - n[1] * math.sin(e), n[0] * math.sin(e) + n[1] * math.cos(e)])
                ax.plot([P[i, 0], P[i, 0] + L * d[0]], [P[i, 1], P[i, 1] + L * d[1]],
                        color="tab:blue", lw=0.8, ls="-" if s > 0 else ":")
        ax.annotate("", xy=P[i] + 0.35 * span * n, xytext=P[i],
                    arrowprops=dict(arrowstyle="->", color="tab:blue", lw=1.5))
        ax.scatter(*P[i], color="tab:red", zorder=3)
        ax.text(*(P[i] - 0.08 * span * n), f" {i}", color="tab:red")
    ax.fill(*P.T, alpha=0.15, color="tab:orange")
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")


def grasp_figure(P, N, mu, *, obj=None, title=None):
    """A matplotlib Figure of one grasp (2-D: cones and overlap region; 3-D: on obj if given)."""
    plt = _plt()
    P = np.asarray(P, float)
    if P.shape[1] == 2:
        fig, ax = plt.subplots(figsize=(6, 6))
        _grasp_2d(ax, P, N, mu)
    else:
        fig = plt.figure(figsize=(6, 6))
        ax = fig.add_subplot(projection="3d")
        if obj is not None:
            _draw_object(ax, obj)
        span = max(np.ptp(P, axis=0).max(), 1.0)
        _grasp_3d(ax, P, N, mu, 0.25 * span)
        ax.set_box_aspect((1, 1, 1))
    if title:
        ax.set_title(title, fontsize=10)
    fig.tight_layout()
    return fig


def save(fig, path):
    # tight: 3-D axes reserve a square box whatever they hold, which left wide empty margins
    fig.savefig(path, dpi=110, bbox_inches="tight", pad_inches=0.05)
    _plt().close(fig)
    return str(path)


def class_figures(obj, P, N, mu, classes, codes, out_dir, stem, per_class=4):
    """One PNG per configuration class of the force-closure grasps; returns {class: path}."""
    import os

    from closure.verdict import Verdict

    plt = _plt()
    os.makedirs(out_dir, exist_ok=True)
    paths = {}
    fc = np.asarray(codes) == int(Verdict.FORCE_CLOSURE)
    for cls in sorted({c for c, f in zip(classes, fc) if f}):
        idx = [i for i, (c, f) in enumerate(zip(classes, fc)) if f and c == cls][:per_class]
        fig = plt.figure(figsize=(2.6 * len(idx), 3.6))
        for j, i in enumerate(idx):
            ax = fig.add_subplot(1, len(idx), j + 1, projection="3d")
            _draw_object(ax, obj)
            _grasp_3d(ax, P[i], N[i], mu, 0.6)
            # the object's true proportions (a cube, a tall cone), zoomed into the panel: a 3-D axes
            # keeps a square box with wide margins otherwise
            lo, hi = np.array([ax.get_xlim(), ax.get_ylim(), ax.get_zlim()]).T
            ax.set_box_aspect(tuple(hi - lo), zoom=1.1)
            ax.set_title(f"triple {i}", fontsize=9)
            ax.set_axis_off()
        fig.subplots_adjust(left=0, right=1, bottom=0, top=0.84, wspace=0)
        fig.suptitle(f"{stem}: force closure, {cls}", fontsize=10)
        slug = "".join(ch if ch.isalnum() else "-" for ch in cls).strip("-")
        while "--" in slug:
            slug = slug.replace("--", "-")
        paths[cls] = save(fig, os.path.join(out_dir, f"{stem}-{slug}.png"))
    return paths
