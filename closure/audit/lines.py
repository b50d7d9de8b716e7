"""verdicts.jsonl's lines for rows whose ids are integers (or the row numbers), written as ASCII
bytes by a compiled loop on all cores: 20-50 ns a row of one core, where Python's f-strings cost
about 0.5 us (docs/design.md, section "Auditing"). The loop is bound by memory: a line is about 60
bytes.

The bytes are exactly those of the Python writer (`closure.audit.run._python_lines`)::

    {"row": R, "id": I, "verdict": "NAME", "filter": true}\\n

R and I in decimal as Python's ``str(int)`` writes them (a minus sign, no leading zeros); I is R
when the rows have no ids. String ids stay on the Python path (their JSON escaping is json's).
Compiled once per installation (about 7 s), then loaded from numba's cache like the batch kernels.
"""

from __future__ import annotations

import numba
import numpy as np
from numba import njit, prange, uint64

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
def _fill(start, j0, j1, ids, has_ids, verdicts, decided, row_prefix, id_prefix, tails, tail_lens, int_min, out,
          pos0):
    """Lines of rows start + j0 .. start + j1 - 1 into out[pos0:]; returns the end position."""
    # the row number is kept as ASCII digits, right-aligned in `count`, and incremented in place
    # (a carry past the last digit is rare): consecutive rows cost no division
    count = np.zeros(24, dtype=np.uint8)
    scratch = np.empty(24, dtype=np.uint8)
    nd = int(_put_int(scratch, uint64(0), start + j0, count, int_min))  # start >= 0
    for b in range(nd):
        count[24 - nd + b] = scratch[b]
    pos = uint64(pos0)
    for j in range(j0, j1):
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


@njit(parallel=True, cache=True)
def _fill_blocks(start, ids, has_ids, verdicts, decided, row_prefix, id_prefix, tails, tail_lens, int_min, out,
                 blocks, ends):
    """`blocks` runs of rows at once, run b into out[b * cap:], cap = its rows * MAX_LINE; ends[b]."""
    n = verdicts.shape[0]
    per = (n + blocks - 1) // blocks
    for b in prange(blocks):
        j0 = min(n, b * per)
        j1 = min(n, j0 + per)
        ends[b] = _fill(start, j0, j1, ids, has_ids, verdicts, decided, row_prefix, id_prefix, tails, tail_lens,
                        int_min, out, b * per * MAX_LINE)


_TABLES = {}


_BUF = [np.zeros(0, dtype=np.uint8)]


def integer_lines(start, verdicts, decided, ids, tails) -> list:
    """The lines of rows start .. start + n - 1: verdicts (n,) int8 codes (-2 .. 2), decided (n,)
    bool; tails[(verdict + 2) * 2 + decided] ends each line; ids None (the row numbers) or an (n,)
    int64 array.

    Returns views of one buffer (one per run of rows, in order; the compiled loop writes the runs
    on all cores) that the next call overwrites: write them out (or copy them) first. The buffer
    is kept from call to call because fresh memory costs a page fault per 4 KiB, which on some
    machines is more than writing the lines."""
    key = id(tails)
    if key not in _TABLES:
        _TABLES[key] = (tails, *_tails(tails))
    _, table, lens = _TABLES[key]
    n = len(verdicts)
    if start < 0 or start + n >= 10 ** 18:  # pragma: no cover (row numbers)
        raise ValueError(f"row numbers from {start}: out of range")
    blocks = max(1, min(numba.get_num_threads(), n // 4096))
    per = (n + blocks - 1) // blocks
    if len(_BUF[0]) < blocks * per * MAX_LINE:
        _BUF[0] = np.zeros(blocks * per * MAX_LINE, dtype=np.uint8)
    out = _BUF[0]
    has = ids is not None
    idv = np.ascontiguousarray(ids, dtype=np.int64) if has else np.zeros(1, dtype=np.int64)
    ends = np.zeros(blocks, dtype=np.int64)
    _fill_blocks(np.int64(start), idv, has, np.ascontiguousarray(verdicts, dtype=np.int8),
                 np.ascontiguousarray(decided, dtype=np.bool_), _ROW, _ID, table, lens, _MIN, out, blocks, ends)
    view = memoryview(out)
    return [view[b * per * MAX_LINE:int(ends[b])] for b in range(blocks)]
