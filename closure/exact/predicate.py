"""A filtered predicate: the float bound decides, the exact value only when it cannot.

As CGAL's Filtered_predicate: the approximate value (an `AF` whose bound
contains the true value) is evaluated first; only when its sign is
`UNDECIDED` is the exact value computed (Fraction or `Surd`) and its sign
taken. Either way the sign is exact. Each call counts one sign test in the
`Stats`: decided by the bound, or exact.

The exact value comes as a thunk, so nothing exact is built while the bound
decides; `lazy` makes the exact inputs shared by several predicates of one
check (the exact rows, a parametrisation) be built once, on first use.
"""

from __future__ import annotations

from closure.exact.filtered import AF, UNDECIDED, Stats
from closure.exact.surd import exact_sign

__all__ = ["filtered_sign", "lazy", "lazy_by_key", "UNDECIDED"]


def filtered_sign(stats: Stats, approx: AF, exact_value) -> int:
    """Sign (-1, 0, 1) of a predicate: `approx` decides, else `exact_value()` (a thunk)."""
    s = approx.sign()
    if s == UNDECIDED:
        stats.exact += 1
        return exact_sign(exact_value())
    stats.decided += 1
    return s


def lazy(fn):
    """A thunk returning fn(), computed on the first call and then kept.

    (The memo of exact inputs: ``rows_ex = lazy(lambda: ...)``; a keyed
    variant is `lazy_by_key`.)
    """
    box = []

    def get():
        if not box:
            box.append(fn())
        return box[0]

    return get


def lazy_by_key(fn):
    """key -> fn(key), each computed on first use and then kept (a dict memo)."""
    memo: dict = {}

    def get(key):
        if key not in memo:
            memo[key] = fn(key)
        return memo[key]

    return get
