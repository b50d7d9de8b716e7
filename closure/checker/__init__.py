"""Pieces of the independent certificate checker (`closure.verify`): the certificate format and the algebraic-force check. Fraction-only; imports nothing from the decision code."""
