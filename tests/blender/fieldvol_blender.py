# What the Blender scripts of the tests share (check_vdb.py, render_vdb.py,
# check_sequence.py): an empty scene with a .vdb (or a sequence of them) imported, a
# Principled Volume reading `density` and `color` as a Blender user sets it up, a
# camera and a sun, a Cycles CPU render (denoising off, transparent film) to a PNG,
# and the checks' bookkeeping (Checks). Run inside Blender (`import bpy`).
import math
import os
import sys

import bpy


class Checks:
    """Named checks: each prints "ok   WHAT" or "FAIL WHAT"; finish() exits 1 when any
    failed, else prints `passed` (the line the shell script looks for)."""

    def __init__(self):
        self.failures = []

    def __call__(self, cond, what):
        print(("ok   " if cond else "FAIL ") + what)
        if not cond:
            self.failures.append(what)

    def finish(self, passed):
        if self.failures:
            print(f"{len(self.failures)} check(s) failed")
            sys.exit(1)
        print(passed)


def scene_to_blender(v):
    """A Y-up scene's point or direction in the file's (Blender's, Z-up) axes, as
    voxelize writes them by default (fileio/scene_axes.h): (x, y, z) -> (x, -z, y)."""
    return (v[0], -v[2], v[1])


def look_rotation(eye, look_at, up=(0, 0, 1)):
    """The Euler rotation of a Blender camera at `eye` looking at `look_at` with `up`
    (a camera looks along its local -Z with +Y up)."""
    from mathutils import Matrix, Vector
    fwd = (Vector(look_at) - Vector(eye)).normalized()
    right = fwd.cross(Vector(up)).normalized()
    cam_up = right.cross(fwd)
    return Matrix((right, cam_up, -fwd)).transposed().to_euler()


def _empty_scene():
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj, do_unlink=True)


def import_vdb(path):
    """Empties the scene, imports the file at the world origin; returns the object."""
    _empty_scene()
    bpy.ops.object.volume_import(filepath=path, align="WORLD", location=(0, 0, 0))
    return bpy.context.selected_objects[0]


def import_vdb_sequence(paths):
    """Empties the scene, imports the files together, as a user selecting them all in
    the file browser does (Blender's sequence detection on); returns the objects made."""
    _empty_scene()
    directory = os.path.dirname(os.path.abspath(paths[0]))
    bpy.ops.object.volume_import(filepath=os.path.abspath(paths[0]), directory=directory,
                                 files=[{"name": os.path.basename(p)} for p in paths],
                                 align="WORLD", location=(0, 0, 0))
    return list(bpy.context.selected_objects)


def principled_volume(vol_obj):
    """A Principled Volume with the density and colour of the file's grids."""
    mat = bpy.data.materials.new("fieldvol")
    mat.use_nodes = True
    nt = mat.node_tree
    for n in list(nt.nodes):
        nt.nodes.remove(n)
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    pv = nt.nodes.new("ShaderNodeVolumePrincipled")
    # Blender 3.x: the attribute names are string inputs of the node.
    pv.inputs["Density Attribute"].default_value = "density"
    pv.inputs["Density"].default_value = 1.0
    pv.inputs["Color Attribute"].default_value = "color"
    pv.inputs["Color"].default_value = (1, 1, 1, 1)
    nt.links.new(pv.outputs["Volume"], out.inputs["Volume"])
    vol_obj.data.materials.clear()
    vol_obj.data.materials.append(mat)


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
