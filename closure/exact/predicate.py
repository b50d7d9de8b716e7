"""A filtered predicate: the float bound decides, the exact value only when it cannot.

As CGAL's Filtered_predicate: the approximate value (an `AF` whose bound
contains the true value) is evaluated first; when its sign is `UNDECIDED`
the same value in double-double with its bound (an `XF`,
`closure.exact.expansion`) is tried, where the caller gives one; only when
that too is undecided is the exact value computed (Fraction or `Surd`) and
its sign taken. Either way the sign is exact. Each call counts one sign test
in the `Stats`: decided by the bound, or fallen back (and then decided by
the double-double stage, or exact).

The exact value comes as a thunk, so nothing exact is built while the bound
decides; `lazy` makes the exact inputs shared by several predicates of one
check (the exact rows, a parametrisation) be built once, on first use.
"""

from __future__ import annotations

from closure.exact.filtered import AF, UNDECIDED, Stats
from closure.exact.surd import exact_sign

__all__ = ["filtered_sign", "lazy", "lazy_by_key", "UNDECIDED"]


def filtered_sign(stats: Stats, approx: AF, exact_value, middle=None) -> int:
    """Sign (-1, 0, 1) of a predicate: `approx` decides, else `middle()` (a thunk giving
    the same value as an `XF`, if given), else `exact_value()` (a thunk)."""
    s = approx.sign()
    if s != UNDECIDED:
        stats.decided += 1
        return s
    stats.exact += 1
    if middle is not None:
        s = middle().sign()
        if s != UNDECIDED:
            stats.expansion += 1
            return s
    return exact_sign(exact_value())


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
