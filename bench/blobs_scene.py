#!/usr/bin/env python3
"""A generated scene of N small Wyvill blobs, as a particle system exports them (issue 18's
"100 000 small blobs"): one field F, the sum of the N kernels (a balanced sum, so the
expression nests log2 N deep), an iso-volume opacity and a colour from F.
  bench/blobs_scene.py [N=100000] [RADIUS=0.025] > blobs.cvg
  build/bin/voxelize blobs.cvg -o blobs.vdb --res 512
  build/bin/render blobs.cvg -o blobs.png --res 64x64
Centres are uniform in [-0.9, 0.9]^3 from a fixed seed, so every run writes the same file."""
import random
import sys

n = int(sys.argv[1]) if len(sys.argv) > 1 else 100000
radius = float(sys.argv[2]) if len(sys.argv) > 2 else 0.025
random.seed(1)
terms = []
for _ in range(n):
    x, y, z = (random.uniform(-0.9, 0.9) for _ in range(3))
    terms.append(f"wyvill(length(p - vec3({x:.4f}, {y:.4f}, {z:.4f})) * {1 / radius:g})")
while len(terms) > 1:
    terms = [f"({terms[i]} + {terms[i + 1]})" if i + 1 < len(terms) else terms[i]
             for i in range(0, len(terms), 2)]
out = sys.stdout
out.write(f"# {n} Wyvill blobs of radius {radius:g} (bench/blobs_scene.py)\n")
out.write(f"field F = {terms[0]}\n")
out.write("object blobs { opacity = clamp(2 * (F - 0.3), 0, 1)  red = clamp(F, 0, 1)  green = 0.5  blue = 0.8 }\n")
out.write("camera { eye = (0, 0, 3.2)  look_at = (0, 0, 0)  up = (0, 1, 0)  fov = 40 }\n")
out.write("light directional { direction = (-1, -1, -1) }\n")
out.write("render { sampling_distance = 0.01  width = 256  height = 256  bounds = (-1, -1, -1, 1, 1, 1) }\n")
