"""Verdicts.

The verdict codes are stable: outside scripts and case files store them.
"""

from enum import IntEnum

__all__ = ["Verdict"]


class Verdict(IntEnum):
    """What a grasp can do.

    FORCE_CLOSURE  the contact wrenches span the whole wrench space.
    EQUILIBRIUM    a nonzero internal force exists but the grasp is not in
                   force closure (the equilibrium is marginal, or the grasp map
                   is rank deficient, e.g. collinear contacts in 3-D).
    NO_EQUILIBRIUM no nonzero internal force exists.
    UNKNOWN        only oracles answer this: the answer lies inside their
                   declared tolerance band.
    """

    FORCE_CLOSURE = 2
    EQUILIBRIUM = 1
    NO_EQUILIBRIUM = 0
    UNKNOWN = -1

