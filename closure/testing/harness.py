"""Differential testing: every method on the same cases, each answer classified.

Methods (``METHODS``; any ``module:function`` with the signature of
`closure.check` is a plug-in that returns a Result, a Verdict, a verdict
name or a bool; plug-ins are imported only by `load_plugin`, for names a
person gave explicitly: a name read from a case file or a campaign folder
is data and never imported):

* ``check``: scalar `closure.check`, its certificate re-checked by
  `closure.verify` (a certificate that fails is an answer "UNVERIFIED");
* ``paper``: the paper's literal procedure (exact arithmetic, no repairs);
* ``plain-float``: the batch algorithm in floats without error bounds (UNKNOWN where it has
  no answer: collinear contacts, frictionless planar contacts);
* ``batch-numpy``: `check_batch`'s numpy kernel (the truth uses numba's);
* the oracles ``socp``, ``socp-cvxpy``, ``hull-inner``, ``hull-outer``,
  ``lp`` and the peer conventions ``graspit``, ``dexnet``: the built-in names of the
  method registry (`oracles.registry`, the ``closure.methods`` entry points);
* plug-ins: ``module:function``, or a name an installed package registers in
  ``closure.methods``; both are imported only by `load_plugin`.

The truth of a case is `check_batch` (numba kernel and exact fallback),
equal to `closure.check` row for row. Against it every other answer is one
of ``RELATIONS``: agree; unknown (the method said UNKNOWN: inside its band);
expected (allowed by the approximation the method declares, `oracles.method.Method`,
in the dimensions where it applies: "inner", inscribed pyramids, may say less than
the truth; "outer", circumscribed ones, more; "binary", a convention, may miss force
closure); real (anything else, including an exception, which is an answer "ERROR").
Binary methods (the peers, every plug-in) are compared on "force closure or not"
only. A plug-in is classified without its description: a name read from a log
imports nothing, and every process classifies it alike.
"""

from __future__ import annotations

import re
import time
import traceback

import numpy as np

from closure.errors import ExactnessLimit, InvalidArgument, InvalidGrasp
from closure.verdict import Verdict
from oracles import registry

__all__ = ["METHODS", "RELATIONS", "CLASSES", "resolve", "load_plugin", "load_plugins", "method_class", "run_method",
           "relation", "truth", "describe", "is_plugin", "is_binary", "is_method_name", "peer_cause"]

RELATIONS = ("agree", "unknown", "expected", "real")
#: the harness's own methods (closure itself); the oracles and peers come from the registry
OWN_METHODS = ("check", "paper", "plain-float", "batch-numpy")
ORACLE_METHODS = registry.builtin_names()
METHODS = OWN_METHODS + ORACLE_METHODS
#: what a campaign runs unless told (the registry's opt-in peer conventions run when named)
DEFAULT_METHODS = tuple(m for m in METHODS if m not in registry.OPT_IN)
#: methods that decide a whole shard at once
VECTOR = ("plain-float", "batch-numpy")
#: the paper's procedure and its float transcription decide three contacts only: on a grasp of k != 3
#: contacts they answer UNKNOWN (`THREE_ONLY_REASON`), never an error
THREE_ONLY = ("paper", "plain-float")
THREE_ONLY_REASON = "a three-contact method: it does not decide grasps of other contact counts"
#: verdict names beyond closure.Verdict that the harness records
ERROR, UNVERIFIED, LIMIT = "ERROR", "UNVERIFIED", "EXACTNESS_LIMIT"


def __getattr__(name):
    if name == "BINARY":
        # built-in methods answering only "force closure or not" (their modules are imported to read it)
        import oracles

        return oracles.BINARY
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _margin(details):
    """A signed margin where the method has one (> 0: force closure side)."""
    if not isinstance(details, dict):
        return None
    for key in ("margin",):
        if isinstance(details.get(key), (int, float)):
            return float(details[key])
    if isinstance(details.get("max_offset"), (int, float)):
        return -float(details["max_offset"])  # origin inside the hull: every facet offset < 0
    return None


#: an entry point's name in the closure.methods group (the grammar, not what is installed)
_ENTRY_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_.-]{0,63}")
_PLUGIN_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*:[A-Za-z_][A-Za-z0-9_]*")


def is_plugin(name):
    """A plug-in's name: ``module:function``, or an entry-point name (letters, digits, ``_.-``)
    that is not closure's own. Decided by the name alone, never by what is installed, so a file
    reads the same on every machine."""
    if not isinstance(name, str) or name in METHODS:
        return False
    return bool((_PLUGIN_NAME if ":" in name else _ENTRY_NAME).fullmatch(name))


def is_method_name(name):
    """A name a file may record: closure's own or a plug-in's (`is_plugin`). Checking it imports
    nothing and reads no package metadata."""
    return isinstance(name, str) and (name in METHODS or is_plugin(name))


def describe(name):
    """The `oracles.method.Method` of a built-in oracle or peer (its module is imported), else None."""
    return registry.load(name) if name in ORACLE_METHODS else None


def _approximation(name):
    """(approximation, dims) the answers of `name` are classified by. A plug-in is "binary"
    everywhere (never "expected"); closure's own non-oracle methods and unknown names are "exact"."""
    if is_plugin(name):
        return "binary", ()
    m = describe(name)
    return (m.approximation, m.dims) if m is not None else ("exact", ())


def load_plugin(name):
    """Import the plug-in checker ``module:function`` and return it.

    `name` is ``module:function`` or a plug-in's name in the ``closure.methods``
    entry points. The one place the harness imports a name. Call it only for
    names given explicitly by a person (``--method`` on the command line, a
    test, a script); `resolve` and `closure.testing.case.replay` never call it.
    """
    if not is_plugin(name):
        raise InvalidArgument(f"method is {name!r:.80}: a plug-in is module:function (for example mypkg.checks:is_fc)"
                              " or a name registered in the closure.methods entry points")
    registered = ":" not in name
    if registered and name not in registry.plugin_names():
        raise InvalidArgument(f"method {name!r}: not one of closure's ({', '.join(METHODS)}), and no installed "
                              "package registers it in the closure.methods entry points; give module:function, "
                              "or install the package that provides it")
    try:
        f = registry.load(name) if registered else registry.load_target(name)
    except Exception as exc:  # a plug-in's import may fail any way (SyntaxError, RuntimeError, ...)
        where = "its entry point" if registered else "module:function of a module on sys.path (PYTHONPATH)"
        raise InvalidArgument(f"method {name!r}: cannot import it ({type(exc).__name__}: {str(exc)[:200]}); "
                              f"check {where}") from None
    if not callable(f):
        raise InvalidArgument(f"method {name!r} is not callable")
    return f


def load_plugins(names):
    """{name: callable} for the plug-in names among `names` (see `load_plugin`)."""
    return {m: load_plugin(m) for m in dict.fromkeys(names) if is_plugin(m)}


def resolve(name, plugins=None):
    """The scalar callable of a method name: a built-in, or a plug-in found in `plugins`
    ({name: callable}, from `load_plugins`). Never imports a plug-in itself."""
    from closure.api import check

    if name == "check":
        return check
    if name == "paper":
        return lambda p, n, m: check(p, n, m, method="paper")
    if name in ORACLE_METHODS:
        return registry.load(name)
    if name in VECTOR:
        return lambda p, n, m: _vector(name, np.asarray(p, float)[None], np.asarray(n, float)[None],
                                       np.broadcast_to(np.asarray(m, float), (len(p),))[None])[0][0]
    if is_plugin(name):
        if plugins and name in plugins:
            return plugins[name]
        raise InvalidArgument(f"method {name!r:.80} is a plug-in not given explicitly: pass --method {name:.80} "
                           "(plug-ins are imported only when named on the command line)")
    raise InvalidArgument(f"method is {name!r}: choose from {', '.join(METHODS)} or give module:function")


def is_binary(name):
    """Compared on "force closure or not" only: a peer convention or a plug-in."""
    return _approximation(name)[0] == "binary"


#: what each kind of method claims, for the report and ``--fail-on``: certified methods claim exact
#: verdicts; oracles claim correctness outside their tolerance band; the baselines (the paper's literal
#: procedure, floats without error bounds) and the peer conventions are expected to differ on the
#: degenerate families: that is what they document; plug-ins are the user's own checkers
CLASSES = ("certified", "oracle", "plugin", "baseline", "peer")
CERTIFIED = ("check", "batch-numpy")
BASELINE = ("paper", "plain-float")


def method_class(name):
    """One of CLASSES."""
    if name in CERTIFIED:
        return "certified"
    if name in BASELINE:
        return "baseline"
    if is_plugin(name):
        return "plugin"
    if is_binary(name):
        return "peer"
    return "oracle"


def _vector(name, P, N, M):
    """(verdict name, margin, details) for each row, from a vectorised method."""
    from closure.batch.driver import check_batch, plain_float

    if name == "plain-float":
        codes = plain_float(P, N, M)
    else:
        codes = check_batch(P, N, M, kernel="numpy")
    return [(Verdict(int(c)).name, None, {}) for c in codes]


def _answer(name, out):
    """Normalise a method's return value to (verdict name, margin, raw dict)."""
    from closure.result import Result

    if isinstance(out, Result):
        return out.verdict.name, _margin(out.details), out.to_dict()
    if isinstance(out, (bool, np.bool_)):
        return (Verdict.FORCE_CLOSURE if out else Verdict.NO_EQUILIBRIUM).name, None, {"returned": bool(out)}
    if isinstance(out, Verdict):
        return out.name, None, {}
    if isinstance(out, str) and out in Verdict.__members__:
        return out, None, {}
    if isinstance(out, (int, np.integer)) and int(out) in [v.value for v in Verdict]:
        return Verdict(int(out)).name, None, {}
    return ERROR, None, {"error": f"returned {type(out).__name__} {out!r:.80}: expected a Result, Verdict or bool"}


def run_method(name, P, N, M, fn=None, plugins=None):
    """One method on one case: (verdict name, margin, raw dict). Never raises (a plug-in that
    was not given in `plugins` is an error answer)."""
    try:
        if name in THREE_ONLY and np.shape(P)[0] != 3:
            return "UNKNOWN", None, {"reason": THREE_ONLY_REASON}
        fn = fn or resolve(name, plugins)
        out = fn(P, N, M)
        if name == "check":
            from closure.verify import verify

            v, m, raw = _answer(name, out)
            if out.certified and not verify(P, N, M, out.certificate):
                return UNVERIFIED, m, raw
            return v, m, raw
        return _answer(name, out)
    except ExactnessLimit as exc:
        return LIMIT, None, {"error": str(exc)}
    except Exception as exc:  # a crash is an answer, recorded, never a lost case
        return ERROR, None, {"error": f"{type(exc).__name__}: {exc}",
                             "traceback": traceback.format_exc(limit=6)}


def truth(P, N, M):
    """Certified verdict names of stacked cases (check_batch; rows beyond exactness: LIMIT), and
    how many rows the float filter decided."""
    from closure.batch.driver import check_batch

    try:
        codes, decided = check_batch(P, N, M, return_filter=True, on_invalid="code")
        names = [Verdict(int(c)).name if c >= -1 else "INVALID" for c in codes]
        return names, int(decided.sum())
    except Exception:  # ExactnessLimit, or anything unforeseen: row by row, so no case is lost
        names, dec = [], 0
        for k in range(len(P)):
            try:
                c, d = check_batch(P[k:k + 1], N[k:k + 1], M[k:k + 1], return_filter=True, on_invalid="code")
                names.append(Verdict(int(c[0])).name if c[0] >= -1 else "INVALID")
                dec += int(d[0])
            except ExactnessLimit:
                names.append(LIMIT)
            except Exception:  # recorded as a case without truth, counted in the summary
                names.append(ERROR)
        return names, dec


def relation(name, verdict, true, dim):
    """How an answer relates to the certified verdict: one of RELATIONS (or None: no truth)."""
    if true not in ("FORCE_CLOSURE", "EQUILIBRIUM", "NO_EQUILIBRIUM"):
        return None  # no certified verdict (exactness limit, invalid input, or a failure of the truth)
    if verdict == true:
        return "agree"
    if verdict == "UNKNOWN":
        return "unknown"
    if verdict in (ERROR, UNVERIFIED, LIMIT):
        return "real"
    approximation, dims = _approximation(name)
    applies = dim in dims
    if approximation == "binary":
        fc = true == "FORCE_CLOSURE"
        if (verdict == "FORCE_CLOSURE") == fc:
            return "agree"
        # a convention on approximate cones (the peers' inscribed pyramids) may miss force closure
        return "expected" if (applies and fc) else "real"
    rank = {"NO_EQUILIBRIUM": 0, "EQUILIBRIUM": 1, "FORCE_CLOSURE": 2}
    # inscribed cones: an answer weaker than the truth; circumscribed: a stronger one
    if approximation == "inner" and applies and verdict != "FORCE_CLOSURE" and rank[true] >= rank[verdict]:
        return "expected"
    if approximation == "outer" and applies and verdict != "NO_EQUILIBRIUM" and rank[true] <= rank[verdict]:
        return "expected"
    return "real"


def peer_cause(name, P, N, M, verdict, true):
    """Why a peer convention's answer parts from the certified verdict (closure/testing/causes.py):
    {cause, how, detail}, or None where it does not (or the method is not a peer)."""
    if method_class(name) != "peer":
        return None
    from closure.testing.causes import classify

    return classify(name, P, N, M, verdict, true, run=resolve(name))


def signature(name, true, verdict, family):
    """Deduplication key of a real disagreement."""
    return f"{name}: {true} -> {verdict} [{family}]"


class Timer:
    def __init__(self):
        self.t = {}

    def add(self, name, dt):
        self.t[name] = self.t.get(name, 0.0) + dt


def run_cases(family, P, N, M, methods, timer=None, plugins=None):
    """Every method on stacked cases. Returns (truth names, filter-decided count, answers), where
    answers[method] is a list of (verdict name, margin) per case."""
    timer = timer or Timer()
    t = time.perf_counter()
    true, decided = truth(P, N, M)
    timer.add("truth", time.perf_counter() - t)
    answers = {}
    for name in methods:
        t = time.perf_counter()
        if name in THREE_ONLY and P.shape[1] != 3:
            answers[name] = [("UNKNOWN", None)] * len(P)
        elif name in VECTOR:
            try:
                answers[name] = [(v, m) for v, m, _ in _vector(name, P, N, M)]
            except (ExactnessLimit, InvalidGrasp):  # a row beyond exactness, or a shape the batch refuses
                answers[name] = [run_method(name, P[k], N[k], M[k])[:2] for k in range(len(P))]
        else:
            fn = resolve(name, plugins)  # campaign() resolved every name before any work: this cannot fail here
            answers[name] = [run_method(name, P[k], N[k], M[k], fn)[:2] for k in range(len(P))]
        timer.add(name, time.perf_counter() - t)
    return true, decided, answers
