"""closure: certified three-finger force-closure checks in 2-D and 3-D.

    import closure
    r = closure.check(points, normals, mu)    # (3, d), d in {2, 3}
    r.verdict, r.certified, r.certificate
    closure.verify(points, normals, mu, r.certificate)
"""

from ._context import STATS as filter_stats
from .api import check
from .batch import INVALID, check_batch
from .collinear import ExactnessLimit
from .contact import Grasp
from .result import Result
from .verdict import InvalidGrasp, Verdict
from .verify import verify

__version__ = "0.1.0"

__all__ = ["check", "check_batch", "INVALID", "verify", "Verdict", "Result", "InvalidGrasp", "ExactnessLimit", "Grasp", "filter_stats",
           "__version__"]
