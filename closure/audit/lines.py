"""verdicts.jsonl's lines for rows whose ids are integers (or the row numbers), written as ASCII
bytes by one compiled loop: a few nanoseconds a row, where Python's f-strings cost about 0.5 us
(docs/design.md, section "Auditing").

The bytes are exactly those of the Python writer (`closure.audit.run._verdict_lines`)::

    {"row": R, "id": I, "verdict": "NAME", "filter": true}\\n

R and I in decimal as Python's ``str(int)`` writes them (a minus sign, no leading zeros); I is R
when the rows have no ids. String ids stay on the Python path (their JSON escaping is json's).
"""

from __future__ import annotations

import numpy as np
from numba import njit, uint64

__all__ = ["integer_lines", "MAX_LINE"]

_ROW = np.frombuffer(b'{"row": ', dtype=np.uint8).copy()
_ID = np.frombuffer(b', "id": ', dtype=np.uint8).copy()
assert len(_ROW) == len(_ID) == 8  # _fill copies them as 8 bytes
#: room for one line: the two prefixes, two 20-character integers and the longest tail (at most 64)
MAX_LINE = 8 + 8 + 20 + 20 + 64


def _tails(tails):
    """The 10 tails (Python strings, None where unused) as a (10, L) uint8 table and their lengths."""
    enc = [(t or "").encode("ascii") for t in tails]
    table = np.zeros((len(enc), max(len(b) for b in enc)), dtype=np.uint8)
    lens = np.zeros(len(enc), dtype=np.int64)
    for k, b in enumerate(enc):
        table[k, :len(b)] = np.frombuffer(b, dtype=np.uint8)
        lens[k] = len(b)
    return table, lens


_MIN = np.frombuffer(b"-9223372036854775808", dtype=np.uint8).copy()

# Indices are uint64 throughout: numba checks a signed index for a negative value (Python's
# wraparound) on every access, which keeps the byte copies from compiling to wide moves and cost
# about three times as much.


@njit(cache=True, inline="always")
def _put_int(out, pos, v, scratch, int_min):
    """Write the int64 `v` in decimal at out[pos:] (pos uint64); returns the new position. (Signed
    int64 arithmetic for the value: mixed with uint64, numba would compute in floats.)"""
    if v == -9223372036854775807 - 1:  # -2^63 has no positive int64 counterpart
        for j in range(uint64(int_min.shape[0])):
            out[pos + j] = int_min[j]
        return pos + uint64(int_min.shape[0])
    if v < 0:
        out[pos] = 45  # "-"
        pos += uint64(1)
        v = -v
    k = 0
    while True:
        q = v // 10
        scratch[k] = 48 + (v - 10 * q)
        v = q
        k += 1
        if v == 0:
            break
    for j in range(k):
        out[pos + uint64(j)] = scratch[k - 1 - j]
    return pos + uint64(k)


@njit(cache=True)
def _fill(start, ids, has_ids, verdicts, decided, row_prefix, id_prefix, tails, tail_lens, int_min, out):
    # the row number is kept as ASCII digits, right-aligned in `count`, and incremented in place
    # (a carry past the last digit is rare): consecutive rows cost no division
    count = np.zeros(24, dtype=np.uint8)
    scratch = np.empty(24, dtype=np.uint8)
    nd = int(_put_int(scratch, uint64(0), start, count, int_min))  # start >= 0
    for b in range(nd):
        count[24 - nd + b] = scratch[b]
    pos = uint64(0)
    for j in range(verdicts.shape[0]):
        for b in range(uint64(8)):
            out[pos + b] = row_prefix[b]
        pos += uint64(8)
        c = uint64(24 - nd)
        for b in range(uint64(nd)):
            out[pos + b] = count[c + b]
        pos += uint64(nd)
        for b in range(uint64(8)):
            out[pos + b] = id_prefix[b]
        pos += uint64(8)
        if has_ids:
            pos = _put_int(out, pos, ids[j], scratch, int_min)
        else:
            for b in range(uint64(nd)):
                out[pos + b] = count[c + b]
            pos += uint64(nd)
        k = uint64((verdicts[j] + 2) * 2) + uint64(decided[j])
        n_tail = uint64(tail_lens[k])
        for b in range(n_tail):
            out[pos + b] = tails[k, b]
        pos += n_tail
        i = 23
        while i >= 24 - nd and count[i] == 57:  # "9": carry
            count[i] = 48
            i -= 1
        if i < 24 - nd:
            nd += 1
            count[i] = 49
        else:
            count[i] += 1
    return int(pos)


_TABLES = {}


_BUF = [np.zeros(0, dtype=np.uint8)]


def integer_lines(start, verdicts, decided, ids, tails) -> memoryview:
    """The lines of rows start .. start + n - 1: verdicts (n,) int8 codes (-2 .. 2), decided (n,)
    bool; tails[(verdict + 2) * 2 + decided] ends each line; ids None (the row numbers) or an (n,)
    int64 array.

    Returns a view of one buffer that the next call overwrites: write it out (or copy it) first.
    The buffer is kept from call to call because fresh memory costs a page fault per 4 KiB, which
    on some machines is more than writing the lines."""
    key = id(tails)
    if key not in _TABLES:
        _TABLES[key] = (tails, *_tails(tails))
    _, table, lens = _TABLES[key]
    n = len(verdicts)
    if start < 0 or start + n >= 10 ** 23:  # pragma: no cover (row numbers)
        raise ValueError(f"row numbers from {start}: out of range")
    if len(_BUF[0]) < n * MAX_LINE:
        _BUF[0] = np.zeros(n * MAX_LINE, dtype=np.uint8)
    out = _BUF[0]
    has = ids is not None
    idv = np.ascontiguousarray(ids, dtype=np.int64) if has else np.zeros(1, dtype=np.int64)
    end = _fill(np.int64(start), idv, has, np.ascontiguousarray(verdicts, dtype=np.int8),
                np.ascontiguousarray(decided, dtype=np.bool_), _ROW, _ID, table, lens, _MIN, out)
    return memoryview(out)[:end]
