# Running fieldvol's command-line tools from Blender: finding `voxelize` and `vdbtools`
# (the add-on's preference, then $FIELDVOL_BIN, then PATH), voxelising a scene, and
# reading a .vdb's metadata (`vdbtools info --json`, since Blender's Python API does not
# expose a grid's metadata). No bpy here: every failure is a FieldvolError whose message
# is what the user sees (voxelize's own file:line:column message for a bad scene).
import json
import os
import shutil
import subprocess


class FieldvolError(Exception):
    pass


PREFERENCE_HINT = ("set the directory that holds voxelize and vdbtools (a build's bin/ "
                   "folder) in Edit > Preferences > Add-ons > fieldvol, or $FIELDVOL_BIN")


def find_tool(name, tools_dir=""):
    """The path of `name` (voxelize, vdbtools): in `tools_dir` when given, else in
    $FIELDVOL_BIN, else on PATH."""
    for d in (tools_dir, os.environ.get("FIELDVOL_BIN", "")):
        if d:
            p = os.path.join(os.path.expanduser(d), name)
            if os.path.isfile(p) and os.access(p, os.X_OK):
                return p
            if d == tools_dir:
                raise FieldvolError(f"fieldvol: no executable '{name}' in '{d}'; {PREFERENCE_HINT}")
    p = shutil.which(name)
    if not p:
        raise FieldvolError(f"fieldvol: '{name}' was not found on PATH; {PREFERENCE_HINT}")
    return p


def _run(argv, what, timeout):
    try:
        r = subprocess.run(argv, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        raise FieldvolError(f"fieldvol: {what} took longer than {timeout} s; stopped")
    except OSError as e:
        raise FieldvolError(f"fieldvol: cannot run '{argv[0]}': {e}")
    if r.returncode != 0:
        # The tools print "tool: error: ..." or file:line:column with the line and a caret.
        msg = (r.stderr or r.stdout).strip() or f"exit status {r.returncode}"
        raise FieldvolError(msg)
    return r


def voxelize(scene_path, vdb_path, resolution=128, extra_args=(), tools_dir="", timeout=3600):
    """Runs `voxelize SCENE -o VDB --res R` (atomic: on failure no file is left)."""
    exe = find_tool("voxelize", tools_dir)
    argv = [exe, scene_path, "-o", vdb_path, "--res", str(int(resolution)), "--quiet"]
    argv += list(extra_args)
    _run(argv, f"voxelising '{scene_path}'", timeout)
    if not os.path.isfile(vdb_path):
        raise FieldvolError(f"fieldvol: voxelize wrote no file '{vdb_path}'")
    return vdb_path


def file_info(vdb_path, tools_dir="", timeout=600):
    """`vdbtools info --json` of the file: {"metadata": {...}, "grids": [...]}."""
    exe = find_tool("vdbtools", tools_dir)
    r = _run([exe, "info", vdb_path, "--json"], f"reading '{vdb_path}'", timeout)
    try:
        return json.loads(r.stdout)
    except ValueError as e:
        raise FieldvolError(f"fieldvol: vdbtools info gave no JSON for '{vdb_path}': {e}")


def scene_view(info):
    """The scene's camera, lights, background and image size in the file's axes (the
    `fieldvol_view` metadata voxelize writes), or None for other files."""
    text = info.get("metadata", {}).get("fieldvol_view")
    if not text:
        return None
    try:
        return json.loads(text)
    except ValueError:
        return None
