# Building the Blender scene for a fieldvol file: the volume object (one object holding
# every grid of the .vdb), its material (Principled Volume: density in the file's units,
# colour from the `color` grid), and, from the scene's own blocks as voxelize records
# them (`fieldvol_view`), the camera, the lights, a black world, the Standard view
# transform and Cycles. Works with the Blender 3.4 and 4.x Python APIs.
import math
import os

import bpy
from mathutils import Matrix, Vector

from .tools import FieldvolError

# Blender's sun strength (irradiance, W/m^2) and point-light power (W) per unit of our
# light intensity: chosen so fig1a's mean brightness in Cycles (a scattering volume,
# tests/blender/addon_compare.py) is near our renderer's (Phong shading of the samples);
# the two models differ, so colours agree in hue, not exactly in value.
SUN_STRENGTH_PER_INTENSITY = 10.0
POINT_POWER_PER_INTENSITY = 40.0


def import_volume(vdb_path, name=None):
    """A volume object of the file's grids at the world origin, its transform the file's
    own (voxelize's files are already Z-up). Raises FieldvolError when Blender cannot
    read the file; nothing is left behind then."""
    name = name or os.path.splitext(os.path.basename(vdb_path))[0]
    vol = bpy.data.volumes.new(name)
    vol.filepath = vdb_path
    grids = vol.grids
    if not grids.load() or len(grids) == 0:
        msg = getattr(grids, "error_message", "") or "no grids"
        bpy.data.volumes.remove(vol)
        raise FieldvolError(f"fieldvol: Blender cannot read '{vdb_path}': {msg}")
    obj = bpy.data.objects.new(name, vol)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def _set_input(node, names, value):
    for n in names:
        if n in node.inputs:
            node.inputs[n].default_value = value
            return True
    return False


def volume_material(obj, grid_names):
    """A Principled Volume reading `density` (sigma per world unit: Blender's density
    with a multiplier of 1) and, when the file has it, `color` as the scattering colour.
    Emission stays off: fieldvol scenes have no emission field."""
    mat = bpy.data.materials.new(obj.name + " (fieldvol)")
    mat.use_nodes = True
    nt = mat.node_tree
    for n in list(nt.nodes):
        nt.nodes.remove(n)
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    pv = nt.nodes.new("ShaderNodeVolumePrincipled")
    pv.location = (-300, 0)
    density = "density" if "density" in grid_names or not grid_names else grid_names[0]
    _set_input(pv, ("Density",), 1.0)
    _set_input(pv, ("Emission Strength",), 0.0)
    if not _set_input(pv, ("Density Attribute",), density):
        # An API without the string inputs: an Attribute node into Density.
        attr = nt.nodes.new("ShaderNodeAttribute")
        attr.attribute_name = density
        nt.links.new(attr.outputs["Fac"], pv.inputs["Density"])
    if "color" in grid_names:
        if not _set_input(pv, ("Color Attribute",), "color"):
            attr = nt.nodes.new("ShaderNodeAttribute")
            attr.attribute_name = "color"
            nt.links.new(attr.outputs["Color"], pv.inputs["Color"])
        _set_input(pv, ("Color",), (1, 1, 1, 1))
    nt.links.new(pv.outputs["Volume"], out.inputs["Volume"])
    obj.data.materials.clear()
    obj.data.materials.append(mat)
    return mat


def look_rotation(eye, look_at, up):
    """The Euler rotation of a Blender camera at `eye` looking at `look_at` with `up`
    (a camera looks along its local -Z with +Y up)."""
    fwd = (Vector(look_at) - Vector(eye)).normalized()
    right = fwd.cross(Vector(up))
    if right.length < 1e-9:  # looking along up: any perpendicular will do
        right = fwd.orthogonal()
    right.normalize()
    cam_up = right.cross(fwd)
    return Matrix((right, cam_up, -fwd)).transposed().to_euler()


def camera_and_lights(view, name="fieldvol"):
    """The scene's camera (vertical field of view) and lights from `fieldvol_view`;
    returns the created objects."""
    created = []
    scene = bpy.context.scene
    c = view.get("camera", {})
    cam_data = bpy.data.cameras.new(name + " camera")
    cam_data.sensor_fit = "VERTICAL"
    cam_data.angle = math.radians(float(c.get("fov", 40.0)))
    cam_data.clip_start = 0.001
    cam = bpy.data.objects.new(name + " camera", cam_data)
    cam.location = Vector(c.get("eye", (0, -3, 0)))
    cam.rotation_euler = look_rotation(c.get("eye", (0, -3, 0)), c.get("look_at", (0, 0, 0)),
                                        c.get("up", (0, 0, 1)))
    scene.collection.objects.link(cam)
    scene.camera = cam
    created.append(cam)
    for i, L in enumerate(view.get("lights", [])):
        color = tuple(float(v) for v in L.get("color", (1, 1, 1)))
        intensity = float(L.get("intensity", 1.0))
        if L.get("kind") == "point":
            data = bpy.data.lights.new(f"{name} light {i}", type="POINT")
            data.energy = POINT_POWER_PER_INTENSITY * intensity
            obj = bpy.data.objects.new(data.name, data)
            obj.location = Vector(L.get("position", (0, 0, 0)))
        else:
            data = bpy.data.lights.new(f"{name} light {i}", type="SUN")
            data.energy = SUN_STRENGTH_PER_INTENSITY * intensity
            data.angle = 0.0  # our directional lights are parallel rays
            obj = bpy.data.objects.new(data.name, data)
            d = Vector(L.get("direction", (-1, -1, -1)))
            obj.rotation_euler = d.to_track_quat("-Z", "Y").to_euler()  # shines along -Z
        data.color = color
        scene.collection.objects.link(obj)
        created.append(obj)
    return created


def render_settings(view):
    """Cycles, the scene's image size, a world that lights nothing (our renderer has no
    light from the background) and shows the scene's background colour to the camera
    only (black by default), and the Standard view transform (our images are plain sRGB)."""
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    if view:
        scene.render.resolution_x = int(view.get("width", 512))
        scene.render.resolution_y = int(view.get("height", 512))
        scene.render.resolution_percentage = 100
    world = bpy.data.worlds.new("fieldvol world")
    scene.world = world
    world.use_nodes = True
    nt = world.node_tree
    for n in list(nt.nodes):
        nt.nodes.remove(n)
    out = nt.nodes.new("ShaderNodeOutputWorld")
    background = [float(v) for v in (view.get("background", (0, 0, 0)) if view else (0, 0, 0))]
    seen = nt.nodes.new("ShaderNodeBackground")
    seen.inputs["Color"].default_value = (*background, 1.0)
    dark = nt.nodes.new("ShaderNodeBackground")
    dark.inputs["Color"].default_value = (0, 0, 0, 1)
    dark.inputs["Strength"].default_value = 0.0
    path = nt.nodes.new("ShaderNodeLightPath")
    mix = nt.nodes.new("ShaderNodeMixShader")
    nt.links.new(path.outputs["Is Camera Ray"], mix.inputs["Fac"])
    nt.links.new(dark.outputs["Background"], mix.inputs[1])
    nt.links.new(seen.outputs["Background"], mix.inputs[2])
    nt.links.new(mix.outputs["Shader"], out.inputs["Surface"])
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"


def setup_file(vdb_path, info, with_view=True):
    """Everything for one .vdb: the volume object and its material; with `with_view`
    and a file voxelize wrote, the scene's camera, lights and render settings. Returns
    the volume object."""
    obj = import_volume(vdb_path)
    grid_names = [g.name for g in obj.data.grids]
    volume_material(obj, grid_names)
    view = info.get("view")
    if with_view and view:
        camera_and_lights(view, obj.name)
    if with_view:
        render_settings(view)
    return obj
