# Headless Blender check of a .vdb written by voxelize (run by tests/cli/blender.sh):
#   blender -b --factory-startup --python check_vdb.py -- FILE.vdb OUT.png x0,y0,z0,x1,y1,z1 VOXEL
# Imports the file, checks grid names/types and the object's bounds against the scene,
# renders it with Cycles on the CPU through a Principled Volume that reads `density`
# and `color`, and checks the image is not empty and shows the scene's colours
# (fig1a: red on the left blob, green on the right). Exits 1 on any failed check.
import math
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fieldvol_blender  # noqa: E402

args = sys.argv[sys.argv.index("--") + 1:]
vdb_path, out_png, bounds_s, voxel_s = args
lo_hi = [float(v) for v in bounds_s.split(",")]
lo, hi = lo_hi[:3], lo_hi[3:]
voxel = float(voxel_s)
failures = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


vol_obj = fieldvol_blender.import_vdb(vdb_path)
volume = vol_obj.data
volume.grids.load()
grids = {g.name: g.data_type for g in volume.grids}
print("grids:", grids)
check(grids.get("density") == "FLOAT", "density is a float grid")
check(grids.get("color") in ("VECTOR_FLOAT", "FLOAT3"), "color is a vec3 float grid")

# Bounds of the imported object in world space against the scene's bounds turned into
# Blender's axes, as voxelize writes the file (the scene's +y up onto Blender's +z).
slo, shi = fieldvol_blender.scene_to_blender(lo), fieldvol_blender.scene_to_blender(hi)
lo, hi = [min(a, b) for a, b in zip(slo, shi)], [max(a, b) for a, b in zip(slo, shi)]
corners = [vol_obj.matrix_world @ __import__("mathutils").Vector(c) for c in vol_obj.bound_box]
blo = [min(c[i] for c in corners) for i in range(3)]
bhi = [max(c[i] for c in corners) for i in range(3)]
print("object bounds:", blo, bhi, "scene bounds:", lo, hi)
slack = 3 * voxel
for i, axis in enumerate("xyz"):
    check(blo[i] >= lo[i] - slack and bhi[i] <= hi[i] + slack,
          f"object {axis} extent [{blo[i]:.3f}, {bhi[i]:.3f}] within the scene bounds")
    check(bhi[i] - blo[i] >= 0.6 * (hi[i] - lo[i]),
          f"object {axis} extent covers most of the scene's {axis} extent")

# A Principled Volume reading density and color.
fieldvol_blender.principled_volume(vol_obj)

# Camera as in fig1a.cvg: at (cx, cy, 4.2) looking down -z with y up, 40 degrees; in
# Blender's axes at (cx, -4.2, cz) looking along +y with z up.
cx, cz = 0.5 * (lo[0] + hi[0]), 0.5 * (lo[2] + hi[2])
fieldvol_blender.camera_and_sun((cx, -4.2, cz), (math.radians(90), 0, 0), 40,
                                (math.radians(110), math.radians(-20), 0))

img = fieldvol_blender.render_png(out_png, 160, 16)
W, H = img.size
px = list(img.pixels)
alpha_sum = 0.0
covered = 0
red_left = green_left = red_right = green_right = 0.0
for y in range(H):
    for x in range(W):
        i = (y * W + x) * 4
        r, g, b, a = px[i:i + 4]
        alpha_sum += a
        if a > 0.05:
            covered += 1
            if x < W // 2:
                red_left += r
                green_left += g
            else:
                red_right += r
                green_right += g
print(f"covered pixels: {covered} of {W*H}; red L/R {red_left:.1f}/{red_right:.1f}; "
      f"green L/R {green_left:.1f}/{green_right:.1f}")
check(covered > 0.05 * W * H, "the render is not empty")
check(red_left > 1.3 * red_right, "red where the scene is red (left blob)")
check(green_right > 1.3 * green_left, "green where the scene is green (right blob)")

if failures:
    print(f"{len(failures)} check(s) failed")
    sys.exit(1)
print("all Blender checks passed")
