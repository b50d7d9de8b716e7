"""The audit's confusion table as a PNG, drawn with numpy and zlib (docs/design.md, section
"Auditing").

matplotlib costs about 1.5 s to import and draw the first figure in a process and 0.25 s for each
later one, more than auditing a million rows: this draws the same table (claimed x certified,
counts in shaded cells, shade ~ log(1 + count), the Blues ramp) with a 5x7 bitmap font scaled 2x,
in a few milliseconds, with no optional dependency.
"""

from __future__ import annotations

import struct
import zlib

import numpy as np

__all__ = ["table_png"]

_FONT = {  # 5 columns x 7 rows, a row per string
    "A": "01110 10001 10001 11111 10001 10001 10001", "B": "11110 10001 10001 11110 10001 10001 11110",
    "C": "01110 10001 10000 10000 10000 10001 01110", "D": "11110 10001 10001 10001 10001 10001 11110",
    "E": "11111 10000 10000 11110 10000 10000 11111", "F": "11111 10000 10000 11110 10000 10000 10000",
    "G": "01110 10001 10000 10111 10001 10001 01111", "H": "10001 10001 10001 11111 10001 10001 10001",
    "I": "01110 00100 00100 00100 00100 00100 01110", "J": "00111 00010 00010 00010 00010 10010 01100",
    "K": "10001 10010 10100 11000 10100 10010 10001", "L": "10000 10000 10000 10000 10000 10000 11111",
    "M": "10001 11011 10101 10101 10001 10001 10001", "N": "10001 10001 11001 10101 10011 10001 10001",
    "O": "01110 10001 10001 10001 10001 10001 01110", "P": "11110 10001 10001 11110 10000 10000 10000",
    "Q": "01110 10001 10001 10001 10101 10010 01101", "R": "11110 10001 10001 11110 10100 10010 10001",
    "S": "01111 10000 10000 01110 00001 00001 11110", "T": "11111 00100 00100 00100 00100 00100 00100",
    "U": "10001 10001 10001 10001 10001 10001 01110", "V": "10001 10001 10001 10001 10001 01010 00100",
    "W": "10001 10001 10001 10101 10101 10101 01010", "X": "10001 10001 01010 00100 01010 10001 10001",
    "Y": "10001 10001 01010 00100 00100 00100 00100", "Z": "11111 00001 00010 00100 01000 10000 11111",
    "0": "01110 10001 10011 10101 11001 10001 01110", "1": "00100 01100 00100 00100 00100 00100 01110",
    "2": "01110 10001 00001 00010 00100 01000 11111", "3": "11111 00010 00100 00010 00001 10001 01110",
    "4": "00010 00110 01010 10010 11111 00010 00010", "5": "11111 10000 11110 00001 00001 10001 01110",
    "6": "00110 01000 10000 11110 10001 10001 01110", "7": "11111 00001 00010 00100 01000 01000 01000",
    "8": "01110 10001 10001 01110 10001 10001 01110", "9": "01110 10001 10001 01111 00001 00010 01100",
    "_": "00000 00000 00000 00000 00000 00000 11111", " ": "00000 00000 00000 00000 00000 00000 00000",
    "\\": "00000 10000 01000 00100 00010 00001 00000", "-": "00000 00000 00000 11111 00000 00000 00000",
    "?": "01110 10001 00001 00010 00100 00000 00100",
}
_GLYPHS = {c: np.array([[b == "1" for b in row] for row in rows.split()], dtype=bool) for c, rows in _FONT.items()}
S = 2  # the font's scale
CW, CH = 6 * S, 7 * S  # a character's advance and height
PAD = 6 * S
LIGHT, DARK = np.array([247, 251, 255]), np.array([8, 48, 107])  # the ends of matplotlib's Blues


def _text(img, x, y, s, color):
    for k, c in enumerate(s.upper()):
        g = _GLYPHS.get(c, _GLYPHS["?"])
        g = np.repeat(np.repeat(g, S, axis=0), S, axis=1)
        x0 = x + k * CW
        region = img[y:y + g.shape[0], x0:x0 + g.shape[1]]
        region[g[:region.shape[0], :region.shape[1]]] = color


def _png(img) -> bytes:
    h, w, _ = img.shape
    raw = np.zeros((h, 1 + 3 * w), dtype=np.uint8)  # filter byte 0 (none) on every scanline
    raw[:, 1:] = img.reshape(h, 3 * w)

    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw.tobytes(), 6)) + chunk(b"IEND", b""))


def table_png(claimed, certified, counts, title="claimed x certified") -> bytes:
    """A PNG of the table: rows `claimed` (labels), columns `certified`, counts (rows x columns)."""
    A = np.array(counts, dtype=float).reshape(len(claimed), len(certified))
    label_w = max([len(s) for s in claimed] + [len("claimed \\ certified")]) * CW + 2 * PAD
    cell_w = max([len(s) for s in certified] + [len(str(int(x))) for x in A.ravel()] + [4]) * CW + 2 * PAD
    cell_h = CH + 2 * PAD
    top = 2 * cell_h
    w, h = label_w + cell_w * len(certified), top + cell_h * max(len(claimed), 1)
    img = np.full((h, w, 3), 255, dtype=np.uint8)
    _text(img, PAD, PAD, title, (0, 0, 0))
    _text(img, PAD, cell_h + PAD, "claimed \\ certified", (90, 90, 90))
    for j, name in enumerate(certified):
        _text(img, label_w + j * cell_w + PAD, cell_h + PAD, name, (0, 0, 0))
    peak = np.log1p(A.max()) if A.size and A.max() > 0 else 1.0
    for i, name in enumerate(claimed):
        y = top + i * cell_h
        _text(img, PAD, y + PAD, name, (0, 0, 0))
        for j in range(len(certified)):
            t = np.log1p(A[i, j]) / peak
            color = np.round(LIGHT + (DARK - LIGHT) * t).astype(np.uint8)
            x = label_w + j * cell_w
            img[y:y + cell_h, x:x + cell_w] = color
            img[y:y + cell_h, x] = img[y, x:x + cell_w] = (200, 200, 200)
            _text(img, x + PAD, y + PAD, str(int(A[i, j])), (255, 255, 255) if t > 0.55 else (0, 0, 0))
    return _png(img)
