"""The verifier's work on one input, counted, never timed (speed is measured by `closure bench`).

`counted(fn)` runs fn() and returns (fn(), calls, units): calls are the Python and builtin
function calls made (sys.setprofile), so reading each row of a list, each number string or each
coefficient counts; units are what `closure.checker.arith.Arith` charged to its work budget
(each big-integer product, division and gcd). Both are deterministic: a test bounds them to
show that a hostile input costs bounded work.
"""

import sys

from closure.checker.arith import Arith


def counted(fn):
    calls, units = [0], [0]
    spend = Arith.spend

    def counting_spend(self, n):
        units[0] += n
        return spend(self, n)

    def count(frame, event, arg):
        calls[0] += 1

    Arith.spend = counting_spend
    sys.setprofile(count)
    try:
        out = fn()
    finally:
        sys.setprofile(None)
        Arith.spend = spend
    return out, calls[0], units[0]
