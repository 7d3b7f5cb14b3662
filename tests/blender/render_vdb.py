# Headless Blender render of a .vdb written by voxelize, with a camera and a sun given
# as in a scene file, and the colour of the object's pixels per image half:
#   blender -b --factory-startup --python render_vdb.py -- FILE.vdb OUT.png \
#       EYE LOOK_AT FOV_DEG LIGHT_DIR [SIZE [SAMPLES]]
# (vectors as x,y,z, in the Y-up scene's axes; the file is in Blender's, as voxelize
# writes it by default). Cycles on the CPU, denoising off, a Principled Volume reading
# `density` and `color` as Blender users set it up (fieldvol_blender.py): Cycles samples
# both grids with plain trilinear weights. Prints, for the pixels with alpha > 0.05 in
# the left and the right half, the count and the mean red, green and blue:
#   half left N R G B
#   half right N R G B
# (tests/cli/blender.sh checks them; check_vdb.py is the import and grid check).
import os
import sys

import bpy
from mathutils import Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fieldvol_blender  # noqa: E402

args = sys.argv[sys.argv.index("--") + 1:]
vdb_path, out_png = args[0], args[1]
eye, look_at = (Vector([float(v) for v in a.split(",")]) for a in args[2:4])
fov = float(args[4])
light_dir = Vector([float(v) for v in args[5].split(",")])
size = int(args[6]) if len(args) > 6 else 160
samples = int(args[7]) if len(args) > 7 else 16

vol_obj = fieldvol_blender.import_vdb(vdb_path)
fieldvol_blender.principled_volume(vol_obj)

# The scene's vectors (y up) in the file's axes (voxelize's default: z up, Blender's).
eye, look_at, light_dir = (Vector(fieldvol_blender.scene_to_blender(v))
                           for v in (eye, look_at, light_dir))
fieldvol_blender.camera_and_sun(eye, fieldvol_blender.look_rotation(eye, look_at), fov,
                                light_dir.to_track_quat("-Z", "Y").to_euler())

img = fieldvol_blender.render_png(out_png, size, samples)
W, H = img.size
px = list(img.pixels)
for name, x0, x1 in (("left", 0, W // 2), ("right", W // 2, W)):
    n = 0
    s = [0.0, 0.0, 0.0]
    for y in range(H):
        for x in range(x0, x1):
            i = (y * W + x) * 4
            if px[i + 3] > 0.05:
                n += 1
                for k in range(3):
                    s[k] += px[i + k]
    m = [v / n if n else 0.0 for v in s]
    print(f"half {name} {n} {m[0]:.5f} {m[1]:.5f} {m[2]:.5f}")
