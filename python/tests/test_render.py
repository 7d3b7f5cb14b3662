"""render(): the CLI's pixels bit for bit (direct, with grids, a .vdb file), output
files, option errors, and Ctrl-C during a render."""
import filecmp
import os
import signal
import threading
import time

import numpy as np
import pytest

import fieldvol
from conftest import run_cli


def test_direct_equals_the_cli(sphere_file, tmp_path):
    run_cli("render", "-q", sphere_file, "-o", tmp_path / "cli.exr")
    scene = fieldvol.Scene.load(sphere_file)
    img = fieldvol.render(scene, tmp_path / "py.exr")
    assert img.shape == (32, 40, 4) and img.dtype == np.float32
    assert img[..., 3].max() > 0.3
    np.testing.assert_array_equal(img, fieldvol.read_image(tmp_path / "cli.exr"))
    assert filecmp.cmp(tmp_path / "cli.exr", tmp_path / "py.exr", shallow=False)


def test_options_equal_the_cli(sphere_file, tmp_path):
    run_cli("render", "-q", sphere_file, "-o", tmp_path / "cli.exr", "--res", "24x20",
            "--eye", "1.5,0.5,1.5", "--light", "dir=1,-1,0,color=1,0.5,0.5", "--no-shadows",
            "--anti-alias", "--tolerance", "0.01", "--set", "r=0.45")
    scene = fieldvol.Scene.load(sphere_file, params={"r": 0.45})
    img = fieldvol.render(scene, res=(24, 20), eye=(1.5, 0.5, 1.5),
                          lights=[{"dir": (1, -1, 0), "color": (1, 0.5, 0.5)}],
                          shadows=False, anti_alias=True, tolerance=0.01)
    np.testing.assert_array_equal(img, fieldvol.read_image(tmp_path / "cli.exr"))


def test_indirect_and_vdb_equal_the_cli(sphere_file, tmp_path):
    vdb = tmp_path / "s.vdb"
    run_cli("voxelize", "-q", sphere_file, "-o", vdb, "--res", "32")
    run_cli("render", "-q", sphere_file, "--volume", vdb, "-o", tmp_path / "ind.exr")
    run_cli("render", "-q", vdb, "-o", tmp_path / "file.exr", "--res", "24x24")
    scene = fieldvol.Scene.load(sphere_file)
    ind = fieldvol.render(scene, volume=vdb)
    np.testing.assert_array_equal(ind, fieldvol.read_image(tmp_path / "ind.exr"))
    direct = fieldvol.render(scene)
    assert not np.array_equal(ind, direct)  # the grids were used
    assert np.abs(ind - direct).max() < 0.2
    img, depth = fieldvol.render(vdb, res=(24, 24), depth=True)
    np.testing.assert_array_equal(img, fieldvol.read_image(tmp_path / "file.exr"))
    assert depth.shape == (24, 24) and np.isinf(depth[0, 0]) and np.isfinite(depth[12, 12])


def test_png_output_and_write_image(sphere_file, tmp_path):
    run_cli("render", "-q", sphere_file, "-o", tmp_path / "cli.png")
    img = fieldvol.render(sphere_file, tmp_path / "py.png")  # a path is loaded as a scene
    assert filecmp.cmp(tmp_path / "cli.png", tmp_path / "py.png", shallow=False)
    fieldvol.write_image(img, tmp_path / "again.exr")
    np.testing.assert_array_equal(fieldvol.read_image(tmp_path / "again.exr"), img)


def test_bad_options(sphere_file, tmp_path):
    scene = fieldvol.Scene.load(sphere_file)
    with pytest.raises(ValueError, match="step= must be a positive"):
        fieldvol.render(scene, step=-1)
    with pytest.raises(ValueError, match="tolerance= sets the adaptive.*step="):
        fieldvol.render(scene, tolerance=0.01, step=0.01)
    with pytest.raises(ValueError, match="res= 0x10"):
        fieldvol.render(scene, res=(0, 10))
    with pytest.raises(ValueError, match="mode='fancy'"):
        fieldvol.render(scene, mode="fancy")
    with pytest.raises(ValueError, match="iso=: give at least one level"):
        fieldvol.render(scene, mode="iso")
    with pytest.raises(ValueError, match="lights: unknown key 'colour_'"):
        fieldvol.render(scene, lights=[{"dir": (1, 0, 0), "colour_": (1, 1, 1)}])
    with pytest.raises(TypeError, match="eye= must be three numbers"):
        fieldvol.render(scene, eye=(1, 2))
    with pytest.raises(ValueError, match="over the limit of 10"):
        fieldvol.render(scene, max_samples=10)
    with pytest.raises(ValueError, match="volume= needs a scene"):
        fieldvol.render(tmp_path / "x.vdb", volume=tmp_path / "y.vdb")
    with pytest.raises(ValueError, match="nothere.vdb"):
        fieldvol.render(tmp_path / "nothere.vdb")
    (tmp_path / "empty.vdb").write_bytes(b"")
    with pytest.raises(ValueError, match="empty.vdb"):
        fieldvol.render(scene, volume=tmp_path / "empty.vdb")
    with pytest.raises(ValueError, match=r"\.tiff"):
        fieldvol.render(scene, tmp_path / "out.tiff")
    with pytest.raises(TypeError):
        fieldvol.render(scene, colour=1)


def test_ctrl_c_stops_a_long_render(sphere_file):
    scene = fieldvol.Scene.load(sphere_file)
    timer = threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGINT))
    start = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        # 29 s uninterrupted on this machine (2 cores)
        fieldvol.render(scene, res=(512, 512), anti_alias=True, max_spp=256, tolerance=1e-5)
    assert time.monotonic() - start < 5
    timer.join()
