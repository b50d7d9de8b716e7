"""closure: certified three-finger force-closure checks in 2-D and 3-D.

    import closure
    r = closure.check(points, normals, mu)    # (3, d), d in {2, 3}
    r.verdict, r.certified, r.certificate
    closure.verify(points, normals, mu, r.certificate)
"""


def _safe_path():
    # `python -m closure` puts the current folder first on sys.path and imports this package before
    # __main__ runs, so every import below (numpy, fractions, ...) would prefer a file such as
    # numpy.py next to a case file someone sent. While `-m closure` is being located (sys.argv[0] is
    # "-m") and closure itself does not live in that folder (a source checkout), drop the entry
    # before importing anything. Only for `-m closure`: another program run with -m keeps its path.
    import os
    import sys

    if sys.flags.safe_path or not sys.path or sys.argv[:1] != ["-m"]:
        return
    argv, module = list(getattr(sys, "orig_argv", []))[1:], None
    for i, arg in enumerate(argv):
        if arg == "-m":
            module = argv[i + 1] if i + 1 < len(argv) else None
            break
        if arg.startswith("-m"):
            module = arg[2:]
            break
    if module not in ("closure", "closure.__main__", "closure.cli"):
        return
    first = os.path.abspath(sys.path[0] or os.curdir)
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    if first == os.path.abspath(os.getcwd()) and first != here:
        del sys.path[0]


_safe_path()

from closure.api import check  # noqa: E402
from closure.audit import AuditReport, audit  # noqa: E402
from closure.batch.driver import INVALID, check_batch  # noqa: E402
from closure.contact import Grasp  # noqa: E402
from closure.core.context import STATS as filter_stats  # noqa: E402
from closure.errors import (  # noqa: E402
    ClosureError,
    ExactnessLimit,
    FileError,
    InvalidArgument,
    InvalidGrasp,
    MissingExtra,
)
from closure.result import Result  # noqa: E402
from closure.verdict import Verdict  # noqa: E402
from closure.verify import verify  # noqa: E402

__version__ = "0.1.0"

__all__ = ["check", "check_batch", "audit", "AuditReport", "INVALID", "verify", "Verdict", "Result", "ClosureError",
           "InvalidGrasp", "InvalidArgument", "FileError", "MissingExtra", "ExactnessLimit", "Grasp",
           "filter_stats", "__version__"]
