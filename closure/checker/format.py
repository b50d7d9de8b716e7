"""The certificate format's name and size bounds, shared by the writer and the reader.

`closure.core.certificate` writes certificates in this format and
`closure.verify` reads them; both import these constants from here, so the
independent checker needs nothing from the decision code. The format itself
is described in `closure.core.certificate`.

Bounds (`BOUNDS`, checked by `closure.verify` before any arithmetic; each
admits everything `check` writes for a three-contact grasp with headroom,
measured over reports/cases, reports/campaigns/*/cases and 300-1,000 grasps
of every generator family):

=================  =========  ================================================
bound              value      why
=================  =========  ================================================
MAX_RADICANDS      16         check writes <= 3 for a planar cone per contact,
                              and up to 12 for collinear 3-D equilibria
MAX_INT_DIGITS     64,000     digits of one numerator or denominator
                              (radicands included); check writes <= 5,800 at
                              ordinary scales, 16,300 for grasps that mix
                              coordinates from 1e-300 to 1e300
MAX_NUMBER_DIGITS  600,000    digits of one number, all its 2^R coefficients;
                              check writes <= 56,200 (near-marginal 3-D)
MAX_TOTAL_DIGITS   4,000,000  digits of the whole certificate; check writes
                              <= 320,000 (near-marginal 3-D), 842,000 for
                              mixed-scale grasps
=================  =========  ================================================
"""

__all__ = ["BOUNDS", "FORMAT", "MAX_INT_DIGITS", "MAX_NUMBER_DIGITS", "MAX_RADICANDS", "MAX_TOTAL_DIGITS"]

FORMAT = "closure-certificate/1"

#: The size bounds of the format (see the table above).
MAX_RADICANDS = 16
MAX_INT_DIGITS = 64_000
MAX_NUMBER_DIGITS = 600_000
MAX_TOTAL_DIGITS = 4_000_000
BOUNDS = {"MAX_RADICANDS": MAX_RADICANDS, "MAX_INT_DIGITS": MAX_INT_DIGITS,
          "MAX_NUMBER_DIGITS": MAX_NUMBER_DIGITS, "MAX_TOTAL_DIGITS": MAX_TOTAL_DIGITS}
