"""One grasp through the batch machinery: `closure.check`'s fast path (docs/design.md, section 4,
"The float path").

`check_one(grasp)` decides a validated `closure.Grasp` with the compiled batch kernel itself
(`numba_kernel.kernel_3d`, `kernel_2d` on one row: serial, so there is no thread pool to wake) and
builds the certificate with the float path (`float_certificate.one_row`: the compiled
`certify_3d`, `certify_2d` that the batch path runs too, then the numpy stages). It returns (verdict,
certificate, details) only where the kernel's float filter decided the row (its codes are exact: a
sign is taken only where its error bound fixes it) and a float certificate was proved; else None,
and the caller runs `closure.core.decide.decide` as before. Verdicts are the same either way.

The kernel decides only non-collinear grasps whose planar cones are wedges or zero (3-D) or that
have friction at every contact (2-D), so details holds ``contacts`` ("triangle") and ``cones``
(3-D: "zero" where the plane misses contact i's cone, the kernel's sign of
``Z = (1+mu^2)(n.nu)^2 - mu^2 |n|^2 |nu|^2``; else "wedge"), exactly as `decide` reports them;
``filter`` counts the scalar filter's signs, none here; ``certificate_path`` is "float" and
``path`` "batch". `decide`'s ``candidates`` and ``passing`` describe its own point test, which
does not run here, and are absent.

Without numba there is no fast path (None for every grasp).

*When it compiles.* Loading kernels numba has cached costs a second or two, and `check_one` does it
on first use. Compiling them (after an install, or where the cache cannot be written) costs about
30 CPU seconds per dimension, which one grasp, or a thousand, would never repay. So while a
dimension's kernels would compile, `check_one` answers DEFER and the caller decides on the exact
path, charging its CPU time here (`charge`); once the exact path has cost the process as much as the
compile would (`COMPILE_COST`), the kernels compile (saying so once on stderr) and the fast path
runs from then on. That is the ski-rental rule: a short job never waits for a compile, and a long
one spends at most about twice what the better choice in hindsight would have. `prepare(d)`
compiles (or loads) at once, for a caller that knows it will check many grasps.
"""

from __future__ import annotations

import numpy as np

from closure.batch import float_certificate as fc
from closure.verdict import Verdict

__all__ = ["COMPILE_COST", "DEFER", "charge", "check_one", "loaded", "prepare"]

_KERNELS: list = []  # [None] without numba, else [(kernel_2d, kernel_3d)], set on first use
_ANNOUNCED: set = set()  # the dimensions whose compile note this process has considered
EQ = int(Verdict.EQUILIBRIUM)
WEDGES = ["wedge", "wedge", "wedge"]

#: CPU seconds the exact path may cost a process before a dimension's kernels compile: about what the
#: compile costs (the batch kernel ~15 s and the certificate routine ~15-19 s from an empty cache,
#: docs/design.md, section "Certificates", "The float path")
COMPILE_COST = 30.0
DEFER = "defer"  # check_one's answer while a compile is not yet worth it
_SPENT = {2: 0.0, 3: 0.0}  # CPU seconds charged to the exact path while deferring, by dimension
_READY: set = set()  # the dimensions whose kernels are loaded, cached, or judged worth compiling


def loaded() -> bool:
    """Is the compiled kernel loaded in this process (or known to be missing)?"""
    return bool(_KERNELS)


def _kernels():
    if not _KERNELS:
        try:
            from closure.batch import numba_kernel as nb
        except ImportError:  # numba not installed: closure.check runs decide alone
            _KERNELS.append(None)
            return None
        from closure.batch.driver import _refresh_stale_cache

        _refresh_stale_cache(nb)
        _KERNELS.append((nb.kernel_2d, nb.kernel_3d))
    return _KERNELS[0]


NOTE = "closure: compiling closure.check's kernels for {d}-D grasps, once, about 35 seconds...\n"


def _say_if_compiling(fn, args, d) -> None:
    """One note on stderr where the batch kernel of dimension d will compile (then the float
    certificates' kernel compiles too, and says nothing more: `float_certificate._run_compiled`
    writes its own note only while no other was written)."""
    from closure.batch.driver import _cache_is_cold, _noted

    if d in _noted or fn.signatures or not _cache_is_cold(fn, args):
        return
    import sys

    _noted.add(d)
    sys.stderr.write(NOTE.format(d=d))
    sys.stderr.flush()


def charge(d: int, seconds: float) -> None:
    """Add the CPU seconds the exact path spent on a grasp of dimension d that check_one deferred."""
    _SPENT[d] += seconds


def _would_compile(d: int, fn, args) -> bool:
    """Would the first fast-path call of dimension d compile the kernel or the certificate routine?"""
    from closure.batch.driver import _cache_is_cold

    if not fn.signatures and _cache_is_cold(fn, args):
        return True
    cert = fc._certify(d)
    if cert is None or cert.signatures:
        return False
    P, M = np.zeros((1, 3, d)), np.zeros((1, 3))
    return _cache_is_cold(cert, (P, P, M, np.zeros(1, dtype=np.int8), np.zeros(1, dtype=np.int8),
                                 np.zeros((1, 6))))


def prepare(d: int | None = None) -> None:
    """Load or compile closure.check's kernels for dimension d (both if None) now, rather than after
    the exact path has repaid the compile (see the module docstring)."""
    for dim in (2, 3) if d is None else (d,):
        _READY.add(dim)
        fns = _kernels()
        if fns is None:
            return
        # both routines are called outright, on a row each: a grasp through check_one would reach the
        # certificate routine only where the kernel decides it and it has a float certificate
        P, M = np.zeros((1, 3, dim)), np.full((1, 3), 0.5)
        P[0, 1, 0] = P[0, 2, 1] = 1.0
        N = np.ascontiguousarray(-P)
        codes, ok, bad = np.empty(1, dtype=np.int8), np.empty(1, dtype=np.bool_), np.empty(1, dtype=np.bool_)
        if dim == 3:
            fns[1](P, N, M, codes, ok, bad, np.empty(1, dtype=np.int8))
        else:
            fns[0](P, N, M, codes, ok, bad)
        if fc._certify(dim) is not None:
            fc._run_compiled(P, N, M, np.full(1, int(Verdict.NO_EQUILIBRIUM), dtype=np.int8))


def check_one(grasp):
    """(verdict code, certificate, details) of a `closure.Grasp`, None, or DEFER: see the module
    docstring."""
    fns = _kernels()
    if fns is None:
        return None
    # fresh C-contiguous writable float64 copies: the one argument type the kernels are compiled for
    # (a Grasp's arrays are read-only)
    P = np.array(grasp.points, dtype=np.float64, order="C")[None]
    N = np.array(grasp.normals, dtype=np.float64, order="C")[None]
    M = np.array(grasp.mu, dtype=np.float64, order="C")[None]
    d = P.shape[2]
    codes, ok, bad = np.empty(1, dtype=np.int8), np.empty(1, dtype=np.bool_), np.empty(1, dtype=np.bool_)
    if d == 3:
        zk = np.empty(1, dtype=np.int8)
        fn, args = fns[1], (P, N, M, codes, ok, bad, zk)
    else:
        fn, args = fns[0], (P, N, M, codes, ok, bad)
    if d not in _READY:
        if _SPENT[d] < COMPILE_COST and _would_compile(d, fn, args):
            return DEFER
        _READY.add(d)
    if d not in _ANNOUNCED:
        _ANNOUNCED.add(d)
        _say_if_compiling(fn, args, d)
    fn(*args)
    if not ok[0]:
        return None
    code = int(codes[0])
    cert = fc.one_row(P, N, M, code) if code != EQ else None
    if cert is None:
        cert = fc.certificates(P, N, M, codes, kernel="numpy")[0]
        if cert is None:
            return None
    z = int(zk[0]) if d == 3 else 0
    cones = ["zero" if z >> i & 1 else "wedge" for i in range(3)] if z else list(WEDGES)
    details = {"contacts": "triangle", "cones": cones, "certificate_path": "float",
               "filter": {"sign_tests": 0, "exact_fallbacks": 0, "fallback_rate": 0.0, "expansion_decided": 0,
                          "exact_decided": 0}, "path": "batch"}
    return code, cert, details
