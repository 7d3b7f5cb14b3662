# The fieldvol add-on for Blender (3.4 and the 4.x API): File > Import > fieldvol scene
# (.cvg) runs `voxelize` on the scene and imports its grids as one volume object with
# its material, camera, lights, world and colour management set up as `render SCENE
# --volume X.vdb` would show them; File > Import > OpenVDB (fieldvol) (.vdb) sets up the
# same material (and the camera and lights, when voxelize wrote the file) for an
# existing file. The tools are found through the add-on's preference, $FIELDVOL_BIN or
# PATH (tools.py); the Blender side is in build.py. Docs: blender/README.md.
bl_info = {
    "name": "fieldvol",
    "author": "fieldvol",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "File > Import > fieldvol scene (.cvg) / OpenVDB (fieldvol)",
    "description": "Voxelise fieldvol scenes and import their grids with material, camera and lights",
    "category": "Import-Export",
}

import os
import tempfile

import bpy
from bpy.props import BoolProperty, IntProperty, StringProperty
from bpy_extras.io_utils import ImportHelper

from . import build, tools
from .tools import FieldvolError


class FieldvolPreferences(bpy.types.AddonPreferences):
    bl_idname = __package__

    tools_dir: StringProperty(
        name="fieldvol tools",
        description="Directory holding voxelize and vdbtools (a build's bin/ folder); empty: "
                    "$FIELDVOL_BIN, then PATH",
        subtype="DIR_PATH",
        default="",
    )

    def draw(self, context):
        self.layout.prop(self, "tools_dir")


def _tools_dir(context, override=""):
    if override:
        return bpy.path.abspath(override)
    addon = context.preferences.addons.get(__package__)
    if addon and addon.preferences and addon.preferences.tools_dir:
        return bpy.path.abspath(addon.preferences.tools_dir)
    return ""


def _info(vdb_path, tools_dir):
    info = tools.file_info(vdb_path, tools_dir)
    info["view"] = tools.scene_view(info)
    return info


def _default_vdb_path(scene_path):
    """Beside the scene (NAME.vdb) when that directory is writable, else Blender's
    temporary directory (which Blender empties when it quits: save the .vdb elsewhere to
    keep it)."""
    base = os.path.splitext(os.path.basename(scene_path))[0] + ".vdb"
    d = os.path.dirname(os.path.abspath(scene_path))
    if os.access(d, os.W_OK):
        return os.path.join(d, base)
    return os.path.join(bpy.app.tempdir or tempfile.gettempdir(), base)


class _ImportOptions:
    """The options both importers share."""
    with_view: BoolProperty(name="Camera, lights and render settings", default=True,
                            description="Also the scene's camera and lights (files voxelize "
                                        "wrote), a black world, the Standard view transform and "
                                        "Cycles")
    tools_dir: StringProperty(name="fieldvol tools", subtype="DIR_PATH", default="",
                              description="Overrides the add-on's preference for this import")


class IMPORT_SCENE_OT_fieldvol_cvg(bpy.types.Operator, ImportHelper, _ImportOptions):
    """Voxelise a fieldvol scene (.cvg) and import its grids, material, camera and lights"""
    bl_idname = "import_scene.fieldvol_cvg"
    bl_label = "Import fieldvol scene"
    bl_options = {"REGISTER", "UNDO"}

    filename_ext = ".cvg"
    filter_glob: StringProperty(default="*.cvg", options={"HIDDEN"})
    resolution: IntProperty(name="Resolution", default=128, min=8, max=4096,
                            description="Voxels along the longest side of the scene's bounds "
                                        "(voxelize --res)")
    vdb_path: StringProperty(name="Grid file", subtype="FILE_PATH", default="",
                             description="Where voxelize writes the .vdb; empty: NAME.vdb beside "
                                         "the scene, else Blender's temporary directory")

    def execute(self, context):
        scene_path = bpy.path.abspath(self.filepath)
        vdb_path = bpy.path.abspath(self.vdb_path) if self.vdb_path else _default_vdb_path(scene_path)
        tdir = _tools_dir(context, self.tools_dir)
        try:
            # voxelize writes atomically and only then is anything created in Blender: a
            # scene that fails leaves no object, no file.
            tools.voxelize(scene_path, vdb_path, self.resolution, tools_dir=tdir)
            info = _info(vdb_path, tdir)
            obj = build.setup_file(vdb_path, info, self.with_view)
        except FieldvolError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        self.report({"INFO"}, f"fieldvol: imported '{scene_path}' as '{obj.name}' ({vdb_path})")
        return {"FINISHED"}


class IMPORT_SCENE_OT_fieldvol_vdb(bpy.types.Operator, ImportHelper, _ImportOptions):
    """Import an OpenVDB file with fieldvol's material (and camera and lights, for files voxelize wrote)"""
    bl_idname = "import_scene.fieldvol_vdb"
    bl_label = "Import OpenVDB (fieldvol)"
    bl_options = {"REGISTER", "UNDO"}

    filename_ext = ".vdb"
    filter_glob: StringProperty(default="*.vdb", options={"HIDDEN"})

    def execute(self, context):
        vdb_path = bpy.path.abspath(self.filepath)
        tdir = _tools_dir(context, self.tools_dir)
        try:
            info = _info(vdb_path, tdir)
        except FieldvolError as e:
            # Without vdbtools the file still imports, with the material only.
            self.report({"WARNING"}, f"{e}; importing without the scene's camera and lights")
            info = {"view": None}
        try:
            obj = build.setup_file(vdb_path, info, self.with_view)
        except FieldvolError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        self.report({"INFO"}, f"fieldvol: imported '{vdb_path}' as '{obj.name}'")
        return {"FINISHED"}


def _menu(self, context):
    self.layout.operator(IMPORT_SCENE_OT_fieldvol_cvg.bl_idname, text="fieldvol scene (.cvg)")
    self.layout.operator(IMPORT_SCENE_OT_fieldvol_vdb.bl_idname, text="OpenVDB (fieldvol) (.vdb)")


_classes = (FieldvolPreferences, IMPORT_SCENE_OT_fieldvol_cvg, IMPORT_SCENE_OT_fieldvol_vdb)


def register():
    for c in _classes:
        bpy.utils.register_class(c)
    bpy.types.TOPBAR_MT_file_import.append(_menu)


def unregister():
    bpy.types.TOPBAR_MT_file_import.remove(_menu)
    for c in reversed(_classes):
        bpy.utils.unregister_class(c)
