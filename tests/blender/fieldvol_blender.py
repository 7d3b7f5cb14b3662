# What the Blender scripts of the tests share (check_vdb.py, render_vdb.py): an empty
# scene with a .vdb imported, a Principled Volume reading `density` and `color` (the
# add-on's, blender/fieldvol_import), a camera and a sun, and a Cycles CPU render (denoising off,
# transparent film) to a PNG. Run inside Blender (`import bpy`).
import math
import os
import sys

import bpy

# The add-on's Blender-side helpers (the material, the camera's rotation).
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "blender"))
from fieldvol_import import build  # noqa: E402


def scene_to_blender(v):
    """A Y-up scene's point or direction in the file's (Blender's, Z-up) axes, as
    voxelize writes them by default (fileio/scene_axes.h): (x, y, z) -> (x, -z, y)."""
    return (v[0], -v[2], v[1])


def look_rotation(eye, look_at, up=(0, 0, 1)):
    """The Euler rotation of a Blender camera at `eye` looking at `look_at` with `up`."""
    return build.look_rotation(eye, look_at, up)


def import_vdb(path):
    """Empties the scene, imports the file at the world origin; returns the object."""
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj, do_unlink=True)
    bpy.ops.object.volume_import(filepath=path, align="WORLD", location=(0, 0, 0))
    return bpy.context.selected_objects[0]


def principled_volume(vol_obj):
    """A Principled Volume with the density and colour of the file's grids: the add-on's
    material (blender/fieldvol_import/build.py), as a user who imports a .vdb gets it."""
    vol_obj.data.grids.load()
    build.volume_material(vol_obj, [g.name for g in vol_obj.data.grids])


def camera_and_sun(location, rotation, fov_deg, sun_rotation):
    """A camera (vertical field of view in degrees) and a sun of strength 3, by their
    Euler rotations (Blender's: a camera looks and a sun shines along its local -Z)."""
    cam_data = bpy.data.cameras.new("cam")
    cam_data.sensor_fit = "VERTICAL"
    cam_data.angle = math.radians(fov_deg)
    cam = bpy.data.objects.new("cam", cam_data)
    cam.location = location
    cam.rotation_euler = rotation
    bpy.context.scene.collection.objects.link(cam)
    bpy.context.scene.camera = cam
    sun_data = bpy.data.lights.new("sun", type="SUN")
    sun_data.energy = 3.0
    sun = bpy.data.objects.new("sun", sun_data)
    sun.rotation_euler = sun_rotation
    bpy.context.scene.collection.objects.link(sun)


def render_png(out_png, size, samples):
    """Cycles on the CPU, `samples` per pixel, no denoising; returns the loaded image."""
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = samples
    scene.cycles.use_denoising = False
    scene.cycles.volume_step_rate = 1.0
    scene.render.resolution_x = size
    scene.render.resolution_y = size
    scene.render.film_transparent = True
    scene.render.image_settings.file_format = "PNG"
    scene.render.image_settings.color_mode = "RGBA"
    scene.render.filepath = out_png
    bpy.ops.render.render(write_still=True)
    return bpy.data.images.load(out_png)
