# Headless Blender check of a frame sequence written by `voxelize --frames` (run by
# tests/cli/blender.sh):
#   blender -b --factory-startup --python check_sequence.py -- STEP_X FILE_0001.vdb ...
# Imports all the files at once as a user does: Blender must make one volume object, a
# sequence (is_sequence) of as many frames as files, whose grids at scene frame k come
# from the k-th file and whose density's bounds move STEP_X along +x a frame (the moving
# ball: tests/data/moving_ball.cvg). No render. Exits 1 on any failed check.
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fieldvol_blender  # noqa: E402

args = sys.argv[sys.argv.index("--") + 1:]
step_x = float(args[0])
paths = args[1:]
check = fieldvol_blender.Checks()


objects = fieldvol_blender.import_vdb_sequence(paths)
check(len(objects) == 1, f"one volume object for {len(paths)} files (got {len(objects)})")
obj = objects[0]
volume = obj.data
check(volume.is_sequence, "the volume is a sequence")
check(volume.frame_duration == len(paths),
      f"the sequence has {len(paths)} frames (frame_duration {volume.frame_duration})")
print("sequence:", volume.filepath, "start", volume.frame_start, "offset", volume.frame_offset,
      "duration", volume.frame_duration)

scene = bpy.context.scene
lows = []
for k in range(len(paths)):
    scene.frame_set(volume.frame_start + k)
    dg = bpy.context.evaluated_depsgraph_get()
    ev = obj.evaluated_get(dg)
    grids = ev.data.grids
    grids.load()
    loaded = os.path.basename(grids.frame_filepath)
    check(loaded == os.path.basename(paths[k]),
          f"scene frame {volume.frame_start + k} reads {os.path.basename(paths[k])} (reads {loaded})")
    check("density" in [g.name for g in grids], f"frame {k + 1} has a density grid")
    xs = [(ev.matrix_world @ __import__("mathutils").Vector(c))[0] for c in ev.bound_box]
    lows.append(min(xs))
print("bounds min x per frame:", lows)
for k in range(1, len(lows)):
    moved = lows[k] - lows[k - 1]
    check(abs(moved - step_x) < 0.2 * step_x,
          f"frame {k + 1}: the ball moved {moved:.3f} along x (expected {step_x})")

check.finish("all Blender sequence checks passed")
