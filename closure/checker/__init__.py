"""Pieces of the independent certificate checker (`closure.verify`): shape (pass 1: grammar, keys,
bounds), arith and claims (pass 2: exact arithmetic with a work budget, and the checks of the
certificate's claims), algebraic (the algebraic-force check). Fraction-only; imports nothing from
the decision code but the certificate format's constants (in shape)."""
