"""voxelize(): the CLI's file, bit for bit (store_fields= too, and Scene.load(fields=)
renders as render --field); voxelize_grids(): the same grids in memory as pyopenvdb
grids; option errors."""
import subprocess

import numpy as np
import pytest

import fieldvol
from conftest import BIN, run_cli, same_vdb_bytes


def test_file_equals_the_cli_file(sphere_file, tmp_path):
    run_cli("voxelize", "-q", sphere_file, "-o", tmp_path / "cli.vdb", "--res", "24", "--half")
    scene = fieldvol.Scene.load(sphere_file)
    stats = fieldvol.voxelize(scene, tmp_path / "py.vdb", res=24, half=True)
    assert [g["name"] for g in stats["grids"]] == ["density", "color", "heat"]
    assert stats["resolution"] == 24
    assert same_vdb_bytes(tmp_path / "cli.vdb", tmp_path / "py.vdb")
    diff = subprocess.run([BIN / "vdbtools", "diff", tmp_path / "cli.vdb", tmp_path / "py.vdb",
                           "--tolerance", "0"], capture_output=True, text=True)
    assert diff.returncode == 0, diff.stdout + diff.stderr


def test_tolerance_params_and_axes(sphere_file, tmp_path):
    run_cli("voxelize", "-q", sphere_file, "-o", tmp_path / "cli.vdb", "--tolerance", "0.05",
            "--set", "r=0.4", "--fields", "density", "--scene-axes")
    scene = fieldvol.Scene.load(sphere_file, params={"r": 0.4})
    stats = fieldvol.voxelize(scene, tmp_path / "py.vdb", tolerance=0.05, fields=["density"],
                              scene_axes=True)
    assert stats["tolerance_met"]
    assert same_vdb_bytes(tmp_path / "cli.vdb", tmp_path / "py.vdb")


def test_stored_fields_as_the_cli(sphere_file, tmp_path):
    run_cli("voxelize", "-q", sphere_file, "-o", tmp_path / "cli.vdb", "--res", "24",
            "--store-fields", "D")
    scene = fieldvol.Scene.load(sphere_file)
    stats = fieldvol.voxelize(scene, tmp_path / "py.vdb", res=24, store_fields=["D"])
    assert [g["name"] for g in stats["grids"]] == ["density", "color", "heat", "D"]
    assert same_vdb_bytes(tmp_path / "cli.vdb", tmp_path / "py.vdb")
    # The field read back from its grid: the image render --field gives, and not the live one.
    run_cli("render", "-q", sphere_file, "--field", f"D={tmp_path / 'py.vdb'}",
            "-o", tmp_path / "cli.png")
    post = fieldvol.Scene.load(sphere_file, fields={"D": tmp_path / "py.vdb"})
    rgba = fieldvol.render(post, output=tmp_path / "py.png")
    live = fieldvol.render(scene)
    assert (tmp_path / "py.png").read_bytes() == (tmp_path / "cli.png").read_bytes()
    assert np.abs(rgba - live).max() > 0  # D came from the grid
    assert np.abs(rgba - live).mean() < 0.01
    with pytest.raises(fieldvol.SceneError, match="no field 'E'"):
        fieldvol.Scene.load(sphere_file, fields={"E": tmp_path / "py.vdb"})
    with pytest.raises(TypeError, match="store_fields="):
        fieldvol.voxelize(scene, tmp_path / "x.vdb", store_fields=3)


def test_grids_in_memory_are_the_files_grids(sphere_file, tmp_path):
    vdb = pytest.importorskip("pyopenvdb", reason="python3-openvdb not installed")
    scene = fieldvol.Scene.load(sphere_file)
    fieldvol.voxelize(scene, tmp_path / "file.vdb", res=24)
    grids, stats = fieldvol.voxelize_grids(scene, res=24)
    assert [g.name for g in grids] == ["density", "color", "heat"]
    assert isinstance(grids[0], vdb.FloatGrid) and isinstance(grids[1], vdb.Vec3SGrid)
    assert grids[0].activeVoxelCount() == stats["grids"][0]["active_voxels"] > 0
    # pyopenvdb writes them; the voxels equal the file voxelize() wrote
    vdb.write(str(tmp_path / "mem.vdb"), grids=grids)
    diff = subprocess.run([BIN / "vdbtools", "diff", tmp_path / "file.vdb", tmp_path / "mem.vdb",
                           "--tolerance", "0"], capture_output=True, text=True)
    assert diff.returncode == 0, diff.stdout + diff.stderr
    # the grids live on after the scene and the call: pyopenvdb owns its share
    del scene
    lo, hi = grids[0].evalActiveVoxelBoundingBox()
    arr = np.zeros(tuple(np.array(hi) - lo + 1), np.float32)
    grids[0].copyToArray(arr, ijk=lo)
    assert arr.max() > 0
    # and renders as voxelize's file does
    np.testing.assert_array_equal(fieldvol.render(tmp_path / "mem.vdb", res=(16, 16)),
                                  fieldvol.render(tmp_path / "file.vdb", res=(16, 16)))


def test_bad_options(sphere_file, tmp_path):
    scene = fieldvol.Scene.load(sphere_file)
    out = tmp_path / "x.vdb"
    with pytest.raises(ValueError, match="res= must be a positive"):
        fieldvol.voxelize(scene, out, res=0)
    with pytest.raises(ValueError, match="tolerance= chooses the voxel size.*res="):
        fieldvol.voxelize(scene, out, res=16, tolerance=0.1)
    with pytest.raises(ValueError, match="max_res= needs tolerance="):
        fieldvol.voxelize(scene, out, max_res=64)
    with pytest.raises(ValueError, match="unknown field 'dens'"):
        fieldvol.voxelize(scene, out, fields=["dens"])
    with pytest.raises(ValueError, match="bounds= must be six"):
        fieldvol.voxelize(scene, out, bounds=(0, 0, 0, 1, 1))
    with pytest.raises(ValueError, match="max_memory="):
        fieldvol.voxelize(scene, out, max_memory="lots")
    with pytest.raises(TypeError):
        fieldvol.voxelize(scene, out, resolution=16)  # not an option
    with pytest.raises(ValueError, match="sphere.cvg"):
        fieldvol.voxelize(scene, sphere_file, res=8)  # the scene itself
    assert not out.exists() and list(tmp_path.iterdir()) == [sphere_file]
