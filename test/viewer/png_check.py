#!/usr/bin/env python3
"""Checks a PNG written by pcl_ipd_viewer, with nothing but the standard library (zlib, struct).

png_check.py FILE [--size WxH] [--not-blank] [--hue DEG:TOL:FRACTION] [--differs OTHER]
                  [--more-hue-than OTHER:DEG:TOL]

--not-blank      at least 5 % of the pixels differ from their row's background and the image
                 has at least 64 distinct colours
--hue D:T:F      at least fraction F of the pixels are saturated (> 0.45) with a hue within T
                 degrees of D (the mesh colour, say)
--differs OTHER  at least 0.5 % of the pixels differ from those of OTHER (same size)
--more-hue-than OTHER:D:T  this image has more pixels of hue D +- T than OTHER
Prints what it measured; exit status 0 when every check passes, 1 otherwise.
"""
import struct
import sys
import zlib


def read_png(path):
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError(f"{path}: not a PNG file")
    pos, idat, header = 8, [], None
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos:pos + 4])
        kind = data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + length]
        pos += 12 + length
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat.append(body)
        elif kind == b"IEND":
            break
    if header is None:
        raise ValueError(f"{path}: no IHDR chunk")
    width, height, depth, colour, _, _, interlace = header
    channels = {2: 3, 6: 4, 0: 1, 4: 2}.get(colour)
    if depth != 8 or channels is None or interlace != 0:
        raise ValueError(f"{path}: unsupported PNG (depth {depth}, colour type {colour}, "
                         f"interlace {interlace})")
    raw = zlib.decompress(b"".join(idat))
    stride = width * channels
    rows, prev = [], bytearray(stride)
    for y in range(height):
        start = y * (stride + 1)
        kind, line = raw[start], bytearray(raw[start + 1:start + 1 + stride])
        for i in range(stride):
            a = line[i - channels] if i >= channels else 0
            b = prev[i]
            c = prev[i - channels] if i >= channels else 0
            if kind == 1:
                line[i] = (line[i] + a) & 255
            elif kind == 2:
                line[i] = (line[i] + b) & 255
            elif kind == 3:
                line[i] = (line[i] + ((a + b) >> 1)) & 255
            elif kind == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[i] = (line[i] + pred) & 255
            elif kind != 0:
                raise ValueError(f"{path}: bad filter type {kind}")
        rows.append([tuple(line[x * channels:x * channels + 3]) if channels >= 3
                     else (line[x * channels],) * 3 for x in range(width)])
        prev = line
    return width, height, rows


def hue_sat(rgb):
    r, g, b = (v / 255.0 for v in rgb)
    hi, lo = max(r, g, b), min(r, g, b)
    if hi <= 0 or hi == lo:
        return 0.0, 0.0
    d = hi - lo
    if hi == r:
        h = ((g - b) / d) % 6
    elif hi == g:
        h = (b - r) / d + 2
    else:
        h = (r - g) / d + 4
    return h * 60.0, d / hi


def hue_count(rows, hue, tol):
    n = 0
    for row in rows:
        for px in row:
            h, s = hue_sat(px)
            if s > 0.45 and min(abs(h - hue), 360 - abs(h - hue)) <= tol:
                n += 1
    return n


def main(argv):
    if len(argv) < 2:
        print(__doc__)
        return 2
    path, args, ok = argv[1], argv[2:], True
    width, height, rows = read_png(path)
    total = width * height
    print(f"{path}: {width}x{height}")

    def fail(msg):
        nonlocal ok
        ok = False
        print("FAIL " + msg)

    i = 0
    while i < len(args):
        opt = args[i]
        val = args[i + 1] if i + 1 < len(args) else None
        i += 1
        if opt == "--size":
            i += 1
            w, h = (int(v) for v in val.lower().split("x"))
            if (w, h) != (width, height):
                fail(f"size {width}x{height}, expected {w}x{h}")
        elif opt == "--not-blank":
            colours = set()
            differing = 0
            for row in rows:
                bg = row[0]
                for px in row:
                    colours.add(px)
                    if max(abs(px[k] - bg[k]) for k in range(3)) > 12:
                        differing += 1
            print(f"  {len(colours)} colours, {100.0 * differing / total:.1f} % foreground")
            if len(colours) < 64 or differing < 0.05 * total:
                fail("image looks blank")
        elif opt == "--hue":
            i += 1
            hue, tol, fraction = (float(v) for v in val.split(":"))
            n = hue_count(rows, hue, tol)
            print(f"  {100.0 * n / total:.2f} % of pixels at hue {hue:g} +- {tol:g}")
            if n < fraction * total:
                fail(f"fewer than {100 * fraction:g} % of pixels have hue {hue:g} +- {tol:g}")
        elif opt == "--differs":
            i += 1
            w2, h2, rows2 = read_png(val)
            if (w2, h2) != (width, height):
                fail(f"{val} has another size")
                continue
            diff = sum(1 for r1, r2 in zip(rows, rows2) for p, q in zip(r1, r2) if p != q)
            print(f"  {100.0 * diff / total:.2f} % of pixels differ from {val}")
            if diff < 0.005 * total:
                fail(f"no different from {val}")
        elif opt == "--more-hue-than":
            i += 1
            other, hue, tol = val.rsplit(":", 2)
            _, _, rows2 = read_png(other)
            mine, theirs = hue_count(rows, float(hue), float(tol)), hue_count(rows2, float(hue),
                                                                             float(tol))
            print(f"  {mine} pixels at hue {hue}, {other} has {theirs}")
            if mine <= theirs:
                fail(f"no more pixels of hue {hue} than {other}")
        else:
            print(f"unknown option {opt}")
            return 2
    print("ok" if ok else "FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv))
    except (OSError, ValueError, zlib.error) as e:
        print(f"FAIL {e}")
        sys.exit(1)
