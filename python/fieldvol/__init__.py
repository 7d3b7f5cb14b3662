"""fieldvol: volume modelling with scalar fields, from Python.

The C++ libraries behind the fieldvol CLIs (the extension module fieldvol._fieldvol):

- Scene.load(path, params={...}) / Scene.parse(text): a .cvg scene; errors raise
  SceneError (a ValueError with file, line, column and message).
- scene.root / scene.object(name) -> Object; object.field("opacity" | attribute) and
  scene.field(name) -> Field; field.values(points), field.bounds(lo, hi),
  field.gradient(points) on NumPy (N, 3) arrays; object.evaluate(points, fields).
- voxelize(scene, "out.vdb", res=..., ...): the voxelize CLI's file;
  voxelize_grids(scene, ...): the same grids in memory, as pyopenvdb grids.
- render(scene_or_path, output=None, ...): an (H, W, 4) float32 premultiplied RGBA
  array, the render CLI's pixels; read_image / write_image for .exr and .png.
"""
from ._fieldvol import (  # noqa: F401
    Field,
    Object,
    Scene,
    SceneError,
    __version__,
    read_image,
    render,
    voxelize,
    voxelize_grids,
    write_image,
)

__all__ = [
    "Field",
    "Object",
    "Scene",
    "SceneError",
    "read_image",
    "render",
    "voxelize",
    "voxelize_grids",
    "write_image",
]
