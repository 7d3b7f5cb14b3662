#!/usr/bin/env python3
"""Synthetic stand-ins for the paper's Figure 3 photo (a wooden board) and video (fire):
board.png (256x128 RGBA) and fire_00.png .. fire_15.png (64x96 RGBA, alpha = flame),
written with the standard library only (zlib + struct). Deterministic.
    python3 data/images/make-images.py [OUT_DIR]"""
import math, os, random, struct, sys, zlib

def png(path, w, h, rows):
    raw = b"".join(b"\x00" + bytes(r) for r in rows)
    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
    data = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0)) + \
        chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    with open(path, "wb") as f:
        f.write(data)

random.seed(7)
G = [[random.random() for _ in range(64)] for _ in range(64)]
def vnoise(x, y):  # smooth value noise on a 64-periodic lattice
    xi, yi = int(math.floor(x)), int(math.floor(y))
    fx, fy = x - xi, y - yi
    sx, sy = fx * fx * (3 - 2 * fx), fy * fy * (3 - 2 * fy)
    g = lambda i, j: G[j % 64][i % 64]
    a = g(xi, yi) + (g(xi + 1, yi) - g(xi, yi)) * sx
    b = g(xi, yi + 1) + (g(xi + 1, yi + 1) - g(xi, yi + 1)) * sx
    return a + (b - a) * sy
def fbm(x, y, o=4):
    return sum(vnoise(x * 2 ** i, y * 2 ** i) / 2 ** i for i in range(o)) / (2 - 2 ** (1 - o))

out = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))
W, H = 256, 128
rows = []
for r in range(H):
    row = []
    for c in range(W):
        x, y = c / W * 8, r / H * 4
        t = (y * 3 + 2.5 * fbm(x * 0.4, y * 0.8)) % 1.0   # grain along the board
        k = 0.55 + 0.45 * math.pow(abs(math.sin(t * math.pi)), 0.4)
        row += [int(180 * k), int(115 * k), int(60 * k), 255]
    rows.append(row)
png(os.path.join(out, "board.png"), W, H, rows)

W, H = 64, 96
for f in range(16):
    rows = []
    for r in range(H):
        row = []
        h = 1 - r / (H - 1)                                 # 0 at the bottom, 1 at the top
        for c in range(W):
            u = (c + 0.5) / W * 2 - 1
            n = fbm(c / 10.0, r / 10.0 + f * 0.9)           # rising turbulence
            width = 0.75 * (1 - h) ** 0.8 + 0.05
            v = max(0.0, 1 - abs(u + 0.25 * (n - 0.5) * h) / width) * (1 - h) ** 0.6 * (0.6 + 0.8 * n)
            v = min(1.0, v * 1.6)
            row += [int(255 * min(1, 1.2 * v + 0.1)), int(255 * min(1, v * v * 1.1)), int(255 * v ** 4 * 0.6),
                    int(255 * min(1.0, v))]
        rows.append(row)
    png(os.path.join(out, "fire_%02d.png" % f), W, H, rows)
print("wrote board.png and fire_00..15.png in", out)
