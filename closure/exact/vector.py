"""Small vector helpers, generic over the number type (float, AF, Fraction, Surd)."""

__all__ = ["dot", "cross3", "sub", "det3"]


def dot(a, b):
    s = a[0] * b[0]
    for x, y in zip(a[1:], b[1:]):
        s = s + x * y
    return s


def cross3(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def sub(a, b):
    return [x - y for x, y in zip(a, b)]


def det3(r0, r1, r2):
    """det of the rows r0, r1, r2, expanded along r0 (this order: the float filter's bounds follow it)."""
    return (r0[0] * (r1[1] * r2[2] - r1[2] * r2[1])
            - r0[1] * (r1[0] * r2[2] - r1[2] * r2[0])
            + r0[2] * (r1[0] * r2[1] - r1[1] * r2[0]))
