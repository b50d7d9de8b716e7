"""Independent exact checker for certificates (docs/design.md, section "Certificates").

Uses only integers and `fractions.Fraction` (and, for algebraic certificate
numbers, a few lines of arithmetic in Q(sqrt D_0, sqrt D_1, ...) written
here). It shares no decision code with the algorithm: it reads the input
floats exactly and checks the certificate's claims directly.

A grasp has k contacts (2 <= k <= 16) and a certificate's internal force k
rows, one per contact in input order.

* FORCE_CLOSURE: the forces are internal (sum f = 0, sum c x f = 0); the
  support S (the contacts with a nonzero force) is not empty; every f_i, i
  in S, is in the relative interior of its cone: ``f.n > 0`` and
  ``|n|^2 |f|^2 - (1+mu^2)(f.n)^2 < 0`` if mu > 0, a positive multiple of n
  if mu = 0; and G restricted to the span of the cones of S maps onto the
  wrench space (rank of the wrenches of a basis of each cone's span: all
  directions if mu > 0, the normal if mu = 0). (G_S(K_S) is then
  G_S(span K_S), all of it, and G(K) contains it.)
* EQUILIBRIUM: a nonzero internal force in the closed cones, and a nonzero
  wrench w with ``-g_i in K_i*`` for each of the k contacts, ``g_i = w_f + w_t x c_i``
  (2-D: ``w_f + w_t perp(c_i)``): ``h.n >= 0`` and
  ``mu^2 |n|^2 |h|^2 <= (1+mu^2)(h.n)^2`` for ``h = -g_i``. Then
  ``w . G f <= 0`` on every admissible f, so G(K) misses an open half-space.
* NO_EQUILIBRIUM: a wrench with the strict dual conditions, so
  ``w . G f < 0`` for every nonzero admissible f.

Inputs. The grasp goes through `closure.contact.as_grasp`, the validation
`check` uses: a grasp `check` rejects raises the same `InvalidGrasp` here.
The certificate is untrusted data, read in two passes: first its shape
(exact keys and types, list lengths before any list is read, canonical
rational strings within `closure.checker.format.BOUNDS`), with no arithmetic;
then the numbers, with every big-integer product, division and gcd charged
to a work budget (`work_budget`, far above what any certificate `check`
writes needs). Anything malformed, beyond the bounds or over the budget
gives False; nothing in a certificate makes `verify` raise. Nothing
process-wide is changed: big integers are read in pieces below Python's
int-string limit.

The first pass is `closure.checker.shape`; the second `closure.checker.arith`
(the numbers, their signs, the budget) and `closure.checker.claims` (the
claims about the grasp). This module only runs them in order, cheap
conditions first: each rational force row is checked in its cone as it is
read, and the balance modulo primes before the rows' common denominator.

Signs of algebraic numbers are exact for any radicands D_j > 0 (squares and
products of other radicands included, every root the positive one): write
``x = A + B sqrt(D)`` with D the highest radicand present; if B = 0 or A and
B agree in sign (A = 0 included) that is the sign (sqrt(D) > 0), otherwise
it is ``sign(A) sign(A^2 - B^2 D)``, recursively in the smaller field. A
binary evaluation with a proven error bound (`Arith.filter_sign`) goes
first and settles every sign it can separate from zero.
"""

from __future__ import annotations

from fractions import Fraction

from closure.checker import arith
from closure.checker.arith import work_budget
from closure.checker.claims import check_forces, check_wrench, int_vector, row_ok, span_rank, support
from closure.checker.shape import Reject, check_shape
from closure.contact import as_grasp

__all__ = ["verify", "work_budget"]


_MISSING = object()


def verify(points, normals=None, mu=None, certificate=_MISSING) -> bool:
    """True iff `certificate` proves its verdict for this grasp, exactly.

    The grasp is given as for `closure.check`: points, normals, mu, or one
    `closure.Grasp` (then normals and mu are omitted, e.g.
    ``verify(grasp, certificate=cert)``). A grasp that `check` rejects raises
    the same `closure.InvalidGrasp`; a certificate that is not well formed,
    is beyond `closure.checker.format.BOUNDS` or over `work_budget` gives False,
    never an error.
    """
    if certificate is _MISSING:
        raise TypeError("verify() needs the certificate: verify(points, normals, mu, certificate)")
    grasp = as_grasp(points, normals, mu)
    d = grasp.dim
    try:
        try:
            verdict, rads, forces, wrench, algebraic, digits = check_shape(certificate, d, len(grasp.points))
        except Reject:
            raise
        except Exception:  # not plain JSON data (e.g. a key whose __eq__ or __hash__ raises)
            return False
        A = arith.Arith(work_budget(digits))
        A.set_radicands(rads)
        cs = [int_vector(c) for c in grasp.points]
        ns = [int_vector(n)[0] for n in grasp.normals]
        mus = [Fraction(float(m)) for m in grasp.mu]
        if forces is not None:
            # rational rows one by one, each checked in its cone as it is read (with its own
            # denominator): a row outside its cone is refused before the others are read
            strict = verdict == "FORCE_CLOSURE"
            read = []
            for r, N, mu in zip(forces, ns, mus):
                read.append(A.vector(r))
                if not rads and not row_ok(A, read[-1], N, mu, strict):
                    return False
            forces = read
        if wrench is not None:
            wf = A.vector(wrench["force"])
            if d == 2:
                t, Lt = A.number(wrench["torque"])
                wrench = (wf, ([t], Lt))
            else:
                wrench = (wf, A.vector(wrench["torque"]))
        if algebraic is not None:
            # an internal force over a real algebraic number (marginal collinear 3-D
            # equilibria); its own bounded, Fraction-only checker
            from closure.checker.algebraic import check_algebraic_force

            exact = ([[Fraction(float(x)) for x in row] for row in grasp.points],
                     [[Fraction(float(x)) for x in row] for row in grasp.normals],
                     [Fraction(float(m)) for m in grasp.mu])
            if not check_algebraic_force(*exact, algebraic):
                return False
        if verdict == "FORCE_CLOSURE":
            # the contacts with a nonzero force carry the closure; the others may be zero
            S = support(A, forces)
            if not S or span_rank(grasp, S) != (3 if d == 2 else 6):
                return False
            return check_forces(A, cs, ns, mus, forces, True, rows_checked=not rads)
        if verdict == "EQUILIBRIUM":
            if algebraic is not None:
                return check_wrench(A, cs, ns, mus, wrench, False)
            return (check_forces(A, cs, ns, mus, forces, False, rows_checked=not rads)
                    and check_wrench(A, cs, ns, mus, wrench, False))
        return check_wrench(A, cs, ns, mus, wrench, True)
    except Reject:
        return False
