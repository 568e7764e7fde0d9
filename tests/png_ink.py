#!/usr/bin/env python3
"""Prints how much of a PNG screenshot is drawn: 'INK_FRACTION COLOURS'.

INK_FRACTION is the share of pixels that are not near-white; COLOURS the number of distinct
colours (quantized to 4 bits per channel) that cover at least 0.05 % of the image. The CLI test
uses it on a headless-Chromium screenshot of a report to check that its plots were rendered, not
only present in the markup. Standard library only (zlib): 8-bit RGB or RGBA, not interlaced.
"""
import struct
import sys
import zlib


def pixels(path):
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise SystemExit(f"{path}: not a PNG")
    pos, idat, width = 8, b"", None
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            if depth != 8 or colour not in (2, 6) or interlace:
                raise SystemExit(f"{path}: expected 8-bit RGB(A), not interlaced")
            bpp = 3 if colour == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw, stride = zlib.decompress(idat), width * bpp
    previous = bytearray(stride)
    for y in range(height):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = previous[i], previous[i - bpp] if i >= bpp else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        previous = line
        for x in range(0, stride, bpp):
            yield line[x], line[x + 1], line[x + 2]


def main():
    counts, total, ink = {}, 0, 0
    for r, g, b in pixels(sys.argv[1]):
        total += 1
        if min(r, g, b) < 235:
            ink += 1
        key = (r >> 4, g >> 4, b >> 4)
        counts[key] = counts.get(key, 0) + 1
    colours = sum(1 for n in counts.values() if n >= 0.0005 * total)
    print(f"{ink / total:.4f} {colours}")


main()
