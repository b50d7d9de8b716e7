"""What the code-faithful peer conventions share: k contacts, frames, wrench rows.

Every function takes k contacts (points and normals (k, 3), mu (k,)), so a
convention follows its tool for any contact count closure accepts. Each tool
takes its own frame and moment centre; they are computed here without BLAS
(elementwise sums in a fixed order), so a convention's wrenches are the same
floats on every CPU. They are not bit-identical to the tool's own (its BLAS,
its compiler): the conventions document the rules, not the last bit.
"""

from __future__ import annotations

import math

import numpy as np

from closure.contact import as_grasp
from closure.verdict import Verdict

from .._common import result, unit_rows

__all__ = ["Contacts", "contacts", "cross", "dot", "norm", "decline", "ToolError", "binary"]


class ToolError(RuntimeError):
    """The tool itself stops here (an assertion, an exception it does not catch): the convention
    has no answer, and says which line of the tool's code raised."""


def cross(a, b):
    """Row-wise a x b for (k, 3) arrays (or (3,) and (k, 3)), elementwise."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    with np.errstate(over="ignore", invalid="ignore"):  # 1e300-sized grasps: inf, as the tools get
        return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
                         a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                         a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


def dot(a, b):
    """Row-wise a . b over the last axis, summed left to right."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    with np.errstate(over="ignore", invalid="ignore"):
        out = a[..., 0] * b[..., 0]
        for j in range(1, a.shape[-1]):
            out = out + a[..., j] * b[..., j]
    return out


def norm(a):
    return np.sqrt(dot(a, a))


class Contacts:
    """k validated contacts: ``points`` (k, 3), ``units`` (the unit normals), ``mu`` (k,)."""

    __slots__ = ("points", "normals", "units", "mu", "k", "dim")

    def __init__(self, points, normals, mu):
        self.points = np.asarray(points, dtype=float)
        self.normals = np.asarray(normals, dtype=float)
        self.mu = np.asarray(mu, dtype=float)
        self.k, self.dim = self.points.shape
        self.units = unit_rows(self.normals)

    def centroid(self):
        return self.points.mean(axis=0)


def contacts(points, normals, mu) -> Contacts:
    """Validated like `closure.check` (InvalidGrasp for what it rejects), as k contacts."""
    g = as_grasp(points, normals, mu)
    return Contacts(g.points, g.normals, g.mu)


def binary(fc: bool, method: str, details: dict, settings: dict):
    """The convention's answer: FORCE_CLOSURE or NO_EQUILIBRIUM, ``details["binary"]``."""
    details = {"binary": True, **details}
    return result(Verdict.FORCE_CLOSURE if fc else Verdict.NO_EQUILIBRIUM, method, details, settings)


def decline(method: str, status: str, reason: str, settings: dict):
    """UNKNOWN: the tool has no answer of this kind for this input (a planar grasp for a 3-D tool,
    a contact count its test is not defined for). Never a disagreement."""
    return result(Verdict.UNKNOWN, method, {"binary": True, "status": status}, settings, reason=reason)


def edges(units, t1, t2, mu, m, *, normalise=False, turn=0.0):
    """(k, m, 3) pyramid edges n + mu (cos a t1 + sin a t2), a = turn + 2 pi j / m, for each contact;
    ``normalise`` divides each by sqrt(1 + mu^2) (unit edges, FRoGGeR's primitive forces)."""
    ang = turn + 2 * math.pi * np.arange(m) / m
    c, s = np.cos(ang), np.sin(ang)
    mu = np.asarray(mu, float)[:, None, None]
    with np.errstate(over="ignore", invalid="ignore"):  # mu near 1e300: inf edges, as the tools get
        e = units[:, None, :] + mu * (c[None, :, None] * t1[:, None, :] + s[None, :, None] * t2[:, None, :])
        if normalise:
            e = e / np.sqrt(1.0 + mu * mu)
    return e


def wrench_rows(points, center, forces, torque_scale=1.0):
    """(k * m, 6) rows (f, torque_scale * (p_i - center) x f) for forces (k, m, 3), contact-major."""
    k, m, _ = forces.shape
    arm = np.asarray(points, float) - np.asarray(center, float)
    tau = cross(np.repeat(arm, m, axis=0), forces.reshape(k * m, 3))
    with np.errstate(over="ignore", invalid="ignore"):
        return np.hstack([forces.reshape(k * m, 3), torque_scale * tau])
