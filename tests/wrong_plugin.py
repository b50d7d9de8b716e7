"""Deliberately wrong plug-in checkers for the harness tests."""

import closure


def flat_is_fc(points, normals, mu):
    """Calls every equilibrium force closure (a flat wrench set counted as spanning): wrong."""
    return closure.check(points, normals, mu).verdict != closure.Verdict.NO_EQUILIBRIUM


def right(points, normals, mu):
    return closure.check(points, normals, mu)
