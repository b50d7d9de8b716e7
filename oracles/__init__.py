"""Independent optimisation oracles that cross-check closure (design section 6).

The hull, SOCP and LP oracles arrive with their own issue; `available()`
lists what is installed so far.
"""

__all__ = ["available"]


def available() -> list[str]:
    """Names of the oracles this installation provides."""
    return []
