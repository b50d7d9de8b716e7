"""The error model: unit roundoff, safety factors and every named bound constant.

binary64, round to nearest: for an operation that neither overflows nor
underflows, ``fl(x op y) = (x op y)(1 + d)`` with ``|d| <= U``; a product
that underflows is off by at most ``ETA`` absolutely. Every float filter
(the scalar `closure.exact.filtered` and the two batch kernels,
`closure.batch.driver` and `closure.batch.numba_kernel`) takes its constants
from here, each named once with its derivation beside it (as in Shewchuk's
predicates). Changing a value changes which signs the filters decide, and so
the filter statistics in reports: the values are fixed.

numba freezes module-level floats as compile-time constants, so the kernels
import them from here like any other module.
"""

from __future__ import annotations

__all__ = [
    "U", "U2", "ETA", "SAFETY", "SQRT_PROP", "SPLIT", "BIG", "TINY",
    "BATCH_SAFETY", "BATCH_SQRT_PROP", "RANGE_LO", "RANGE_HI", "RHO_MAX",
    "C1_REL", "C1_ABS", "C2_REL", "C2_ABS", "C3_REL", "C3_ABS", "DOT3_REL", "DOT3_ETA",
    "XF_ADD", "XF_MUL", "XF_ROUND", "XF_LOWER",
]

# --- the arithmetic -----------------------------------------------------------------

#: unit roundoff of binary64: half an ulp of 1, the relative error of one rounding
U = 2.0 ** -53
#: 2U (machine epsilon): the batch kernels charge this per operation, twice the true
#: rounding, so that the bound's own rounding needs only a small `BATCH_SAFETY`
U2 = 2.0 ** -52
#: smallest subnormal: the absolute error of a product that underflows
ETA = 2.0 ** -1074

# --- the scalar filter (`closure.exact.filtered`: AF, AA) ---------------------------

#: The bound e is itself computed in floats, from nonnegative sums and products: each
#: such operation loses at most a relative 2U (charged conservatively), so over a chain
#: of n <= 2^30 of them the computed e falls short of the true bound by at most a factor
#: 1 + n 2U = 1 + 2^-22 (to first order), and ``|v| > e * SAFETY`` is a sign.
#: Scalar set-up chains have no fixed length, hence the generous n.
SAFETY = 1.0 + 2.0 ** -22
#: sqrt: the propagated part ``min(sqrt(e), e / r)`` is itself rounded (a square root
#: or a division: relative U each); the factor 1 + 4U covers that with room to spare
SQRT_PROP = 1.0 + 4 * U
#: Veltkamp's splitter 2^27 + 1: a = ah + al with ah, al of 26 bits (Dekker's TwoProduct)
SPLIT = 134217729.0
#: above this, SPLIT * a may overflow (2^995 * 2^27 < 2^1023 with room for the sums)
BIG = 2.0 ** 995
#: below this, TwoProduct's error term may underflow: a b - fl(a b) is a multiple of
#: ulp(a) ulp(b) > 2^-106 |a b|, a float only while that is >= 2^-1074; at 2^-969 the
#: margin was one binade (and |a b| may sit just under a p that rounded up to it)
TINY = 2.0 ** -960

# --- the double-double stage (`closure.exact.expansion`: XF) -----------------------

#: two roundings of a sum of three terms, as in XF sqrt's residual v = fl(fl(a + b) + c):
#: |v - (a + b + c)| <= U |a + b| + U (|a + b| (1 + U) + |c|) <= (2U + U^2)(|a| + |b| + |c|);
#: 4U covers it with room (XF addition itself needs no constant: its remainders are exact)
XF_ADD = 4 * U
#: XF multiplication: h_a h_b = p + p_e exactly (TwoProduct); the three cross terms
#: t1 = h_a l_b, t2 = l_a h_b, t3 = l_a l_b are rounded (U each, relative, plus eta / 2
#: absolute if one underflows) and the four small parts summed in three roundings
#: (gamma_3 <= 3U (1 + 4U)): the total is at most (U / (1 - U) + gamma_3)(|p_e| + sum |t_i|)
#: + 2 eta <= 4.0001 U (...) + 2 eta; XF_MUL = 8U and 4 eta cover it with room
XF_MUL = 8 * U
#: XF sqrt: the Newton correction res / (2r) is one rounded division (2r is exact):
#: relative U / (1 - U) < 2U of the computed quotient
XF_ROUND = 2 * U
#: a rounded-down factor: a lower bound computed as fl(fl(a - b) * XF_LOWER) is below
#: a - b (two roundings of relative U each, 4U = 2^-51 covers both), and
#: |h + l| >= |h| (1 - U) >= |h| XF_LOWER for a double-double
XF_LOWER = 1.0 - 4 * U

# --- the batch kernels (`closure.batch.driver` F, `closure.batch.numba_kernel`) -----

#: The kernels' bound, too, is computed in floats (2U per nonnegative operation, as for
#: SAFETY); their chains are fixed and short, and 1 + 2^-40 covers n <= 2^11 of them
#: (n 2U = 2^-41, to first order). A separate factor from the scalar SAFETY, on
#: purpose: the kernels also charge U2 = 2U per operation where a rounding costs U, so
#: their bound already has slack; each factor is the one its filter's recorded decided
#: counts were measured with.
BATCH_SAFETY = 1.0 + 2.0 ** -40
#: sqrt in the kernels: as `SQRT_PROP`, written in U2 (1 + 4 U2 = 1 + 2^-50)
BATCH_SQRT_PROP = 1.0 + 4 * U2

#: The compiled point test works in relative error: every structural non-zero entry
#: of H must lie in [RANGE_LO, RANGE_HI], so products of three entries (and of three
#: entries and a probe coordinate near 1) neither underflow nor overflow
#: (2^-900 and 2^900 are far inside binary64), ...
RANGE_LO = 2.0 ** -300
RANGE_HI = 2.0 ** 300
#: ... and carry a relative error bound rho <= RHO_MAX, so the second-order terms of
#: the constants below (rho^2, rho U, U^2, each at most 2^-20 times a first-order
#: term) fit in their margins
RHO_MAX = 2.0 ** -20

#: Each constant C = C_REL * rho + C_ABS * U2 bounds |exact - float| / (|T1| + |T2|)
#: of one value of the point test (rho: the largest relative error of an H entry);
#: the comparison is then ``|v| > C (|T1| + |T2|) * BATCH_SAFETY``.
#:
#: C3, a row's value on a candidate of two contacts' rows: T1 + T2, each term a
#: triple product of H entries (three factors within rho: 3 rho + O(rho^2)) and
#: three roundings (two products and the sum: 3U); 0.02 rho absorbs the second-order
#: terms ((1 + rho)^3 - 1 - 3 rho <= 3.001 rho^2 <= 0.01 rho for rho <= RHO_MAX, plus
#: the cross terms with U), and 4 U2 = 8U covers 3U with the same slack.
C3_REL, C3_ABS = 3.02, 4.0
#: C2, the candidate of one contact's own two rows: a 2x2 minor p1 - p2, each product
#: of two entries within rho (2 rho) and three roundings (two products, one
#: difference: 3U <= 3 U2); 0.02 rho absorbs the second-order terms as for C3.
C2_REL, C2_ABS = 2.02, 3.0
#: C1, a row's value at the probe point (`_probe_is_interior`): T1 + T2 with one H
#: entry (rho) times an exact probe coordinate in each term, each term through two
#: roundings (its product and the sum): rho + 3U to first order, as derived there;
#: 0.01 rho and 4 U2 = 8U absorb the second-order terms.
C1_REL, C1_ABS = 1.01, 4.0

#: DOT3, a sign of the planar k-contact kernel (`closure.batch.numba_many`): S = fl(fl(fl(x0 y0) +
#: fl(x1 y1)) + fl(x2 y2)) for floats x_t, y_t within xe_t, ye_t of exact x*_t, y*_t. Then
#: |x* . y* - sum x_t y_t| <= sum (|x_t| ye_t + xe_t |y_t| + xe_t ye_t) exactly (the product
#: rule), and each term x_t y_t passes at most three roundings (its product, two sums), so
#: |S - sum x_t y_t| <= gamma_3 sum |x_t y_t| + 3 ETA / 2 (1 + U)^2, gamma_3 = 3U / (1 - 3U) <
#: 3.0001 U, where a product that underflows is off by at most ETA / 2 and sums round only in the
#: normal range. The kernels' convention charges U2 per rounding: DOT3_REL = 3 U2 = 6U covers
#: gamma_3 twice over, and DOT3_ETA = 3 ETA (one per product, as the kernels' products charge)
#: covers the underflow part. The bound ``sum |x_t| (ye_t + DOT3_REL |y_t|) + xe_t (|y_t| + ye_t)
#: + DOT3_ETA`` is computed in floats from nonnegative terms in a chain far shorter than 2^11
#: operations: ``|S| > bound * BATCH_SAFETY`` is a sign.
DOT3_REL = 3 * U2
DOT3_ETA = 3 * ETA
