# Headless check of the fieldvol Blender add-on (blender/fieldvol_import; run by
# tests/cli/blender_addon.sh):
#   blender -b --factory-startup --python addon_check.py -- ADDON_PARENT BIN_DIR TMP SIZE SAMPLES SCENE...
# For each scene: File > Import > fieldvol scene through the add-on's operator (it runs
# voxelize), a Cycles CPU render (denoising off, transparent film) from the camera the
# add-on made, and `render SCENE --volume` of the same file at the same size, then:
#  - the silhouette: RMSE of alpha between the two images;
#  - the colours: the image cut into 4x4 tiles, each tile where both images cover at
#    least a quarter of the pixels compared by its mean chromaticity (r, g, b over
#    r + g + b): the largest difference over the tiles. (Cycles scatters light in the
#    volume, our renderer shades the samples with Phong's model: brightness differs,
#    hue must not; a fringe of another object's colour shows as a hue change.)
# Then File > Import > OpenVDB (fieldvol) of the first file, and the bad input: a scene with an error (the message names file:line:column, no
# object and no .vdb are left) and a tools directory without voxelize (the message
# names the preference). Prints "ok"/"FAIL" lines and exits 1 on any failure.
import math
import os
import subprocess
import sys

import bpy

args = sys.argv[sys.argv.index("--") + 1:]
addon_parent, bin_dir, tmp = args[0], args[1], args[2]
size, samples = int(args[3]), int(args[4])
scenes = args[5:]
sys.path.insert(0, addon_parent)
import fieldvol_import  # noqa: E402

fieldvol_import.register()
failures = []
# Stated tolerances per scene: (alpha RMSE, tile chromaticity), about 1.5x what was
# measured at 96x96, 16 samples (tests/cli/blender_addon.sh gives the numbers).
TOLERANCES = {"fig1a": (0.1, 0.12), "smoke": (0.07, 0.015), "marble": (0.05, 0.01)}
DEFAULT_TOLERANCE = (0.1, 0.1)


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


def run_import(**kw):
    """The operator's result; in background mode Blender raises the operator's error
    report as RuntimeError: returned as CANCELLED with the message."""
    try:
        return bpy.ops.import_scene.fieldvol_cvg(**kw), ""
    except RuntimeError as e:
        return {"CANCELLED"}, str(e)


def clear():
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj, do_unlink=True)
    for vol in list(bpy.data.volumes):
        bpy.data.volumes.remove(vol)


def pixels(path):
    img = bpy.data.images.load(path, check_existing=False)
    w, h = img.size
    px = list(img.pixels)
    bpy.data.images.remove(img)
    return w, h, px


def tile_chroma(w, h, px, n=4):
    """Per tile: (covered fraction, mean chromaticity r, g, b) over alpha > 0.05."""
    out = {}
    for ty in range(n):
        for tx in range(n):
            cnt, s, tot = 0, [0.0, 0.0, 0.0], 0
            for y in range(ty * h // n, (ty + 1) * h // n):
                for x in range(tx * w // n, (tx + 1) * w // n):
                    i = (y * w + x) * 4
                    tot += 1
                    if px[i + 3] > 0.05:
                        r, g, b = px[i:i + 3]
                        t = r + g + b
                        if t > 1e-3:
                            cnt += 1
                            s = [s[0] + r / t, s[1] + g / t, s[2] + b / t]
            out[(tx, ty)] = (cnt / tot, [v / cnt if cnt else 0 for v in s])
    return out


for scene_path in scenes:
    name = os.path.splitext(os.path.basename(scene_path))[0]
    clear()
    vdb = os.path.join(tmp, name + ".vdb")
    res, msg = run_import(filepath=scene_path, resolution=96, vdb_path=vdb, tools_dir=bin_dir)
    check(res == {"FINISHED"}, f"{name}: the add-on imported the scene {msg}")
    if res != {"FINISHED"}:
        continue
    vols = [o for o in bpy.data.objects if o.type == "VOLUME"]
    check(len(vols) == 1, f"{name}: one volume object")
    vol = vols[0]
    grids = [g.name for g in vol.data.grids]
    check("density" in grids, f"{name}: the object holds the density grid ({grids})")
    mat = vol.data.materials[0] if vol.data.materials else None
    check(mat is not None and any(n.type == "PRINCIPLED_VOLUME" for n in mat.node_tree.nodes),
          f"{name}: a Principled Volume material")
    scene = bpy.context.scene
    check(scene.camera is not None, f"{name}: the scene's camera")
    check(any(o.type == "LIGHT" for o in bpy.data.objects), f"{name}: the scene's light")
    check(scene.view_settings.view_transform == "Standard", f"{name}: Standard view transform")
    # Render both at size x size.
    scene.render.resolution_x = scene.render.resolution_y = size
    scene.cycles.device = "CPU"
    scene.cycles.samples = samples
    scene.cycles.use_denoising = False
    scene.cycles.volume_step_rate = 1.0
    scene.render.film_transparent = True
    scene.render.image_settings.file_format = "PNG"
    scene.render.image_settings.color_mode = "RGBA"
    blender_png = os.path.join(tmp, name + "_blender.png")
    scene.render.filepath = blender_png
    bpy.ops.render.render(write_still=True)
    ours_png = os.path.join(tmp, name + "_ours.png")
    r = subprocess.run([os.path.join(bin_dir, "render"), "-q", scene_path, "--volume", vdb,
                        "--res", f"{size}x{size}", "-o", ours_png], capture_output=True, text=True)
    check(r.returncode == 0, f"{name}: render --volume ({r.stderr.strip()[:200]})")
    if r.returncode != 0:
        continue
    wb, hb, pb = pixels(blender_png)
    wo, ho, po = pixels(ours_png)
    check((wb, hb) == (wo, ho), f"{name}: same image size")
    n = wb * hb
    alpha_rmse = math.sqrt(sum((pb[4 * i + 3] - po[4 * i + 3]) ** 2 for i in range(n)) / n)
    tol_alpha, tol_chroma = TOLERANCES.get(name, DEFAULT_TOLERANCE)
    check(alpha_rmse <= tol_alpha, f"{name}: silhouette alpha RMSE {alpha_rmse:.4f} <= {tol_alpha}")
    tb, to = tile_chroma(wb, hb, pb), tile_chroma(wo, ho, po)
    worst, where, compared = 0.0, None, 0
    for k in tb:
        if tb[k][0] >= 0.25 and to[k][0] >= 0.25:
            compared += 1
            d = max(abs(a - b) for a, b in zip(tb[k][1], to[k][1]))
            if d > worst:
                worst, where = d, k
    check(compared >= 2, f"{name}: {compared} tiles covered in both images")
    check(worst <= tol_chroma, f"{name}: largest tile chromaticity difference {worst:.4f} <= "
                               f"{tol_chroma} (tile {where})")
    # Brightness, for the record (the lighting models differ): covered pixels' mean.
    mb = [sum(pb[4 * i + c] for i in range(n) if pb[4 * i + 3] > 0.05) for c in range(3)]
    mo = [sum(po[4 * i + c] for i in range(n) if po[4 * i + 3] > 0.05) for c in range(3)]
    print(f"info {name}: mean brightness Blender / ours = {sum(mb) / max(sum(mo), 1e-9):.3f}")

# File > Import > OpenVDB (fieldvol) of a file voxelize wrote: the same material, camera
# and lights from its metadata.
clear()
first = os.path.join(tmp, os.path.splitext(os.path.basename(scenes[0]))[0] + ".vdb")
cams_before = len(bpy.data.cameras)
try:
    res = bpy.ops.import_scene.fieldvol_vdb(filepath=first, tools_dir=bin_dir)
except RuntimeError as e:
    res = {"CANCELLED"}
    print(e)
vols = [o for o in bpy.data.objects if o.type == "VOLUME"]
check(res == {"FINISHED"} and len(vols) == 1 and vols[0].data.materials,
      "the .vdb importer: one volume object with its material")
check(len(bpy.data.cameras) == cams_before + 1 and bpy.context.scene.camera is not None,
      "the .vdb importer: the scene's camera from the file's metadata")

# Bad input: a scene with an error.
clear()
bad = os.path.join(tmp, "bad.cvg")
with open(bad, "w") as f:
    f.write("object a { opacity = 0.5 * (x + }\nscene = a\n")
bad_vdb = os.path.join(tmp, "bad.vdb")
res, msg = run_import(filepath=bad, vdb_path=bad_vdb, tools_dir=bin_dir)
check(res == {"CANCELLED"} and f"{bad}:1:" in msg,
      f"a bad scene cancels the import with file:line:column ({msg.strip()[:100]})")
check(not bpy.data.objects and not bpy.data.volumes, "a bad scene leaves no object")
check(not os.path.exists(bad_vdb), "a bad scene leaves no .vdb")
try:
    fieldvol_import.tools.voxelize(bad, bad_vdb, tools_dir=bin_dir)
    check(False, "the error reaches the add-on")
except fieldvol_import.tools.FieldvolError as e:
    check(f"{bad}:1:" in str(e), f"the message names file:line:column ({str(e).splitlines()[0]})")
# A tools directory without voxelize.
try:
    fieldvol_import.tools.voxelize(scenes[0], bad_vdb, tools_dir=tmp)
    check(False, "a missing voxelize is reported")
except fieldvol_import.tools.FieldvolError as e:
    check("Preferences" in str(e), f"a missing voxelize names the preference ({e})")
res, msg = run_import(filepath=scenes[0], vdb_path=bad_vdb, tools_dir=tmp)
check(res == {"CANCELLED"} and not bpy.data.objects and "Preferences" in msg,
      "a missing voxelize cancels the import, naming the preference")

if failures:
    print(f"{len(failures)} add-on check(s) failed")
    sys.exit(1)
print("all add-on checks passed")
