"""Shared fixtures of the fieldvol Python tests: the CLIs (FIELDVOL_BIN), the source
tree (FIELDVOL_SOURCE_DIR), both set by run_tests.sh, and small scenes."""
import os
import pathlib
import subprocess

import pytest

BIN = pathlib.Path(os.environ.get("FIELDVOL_BIN", "build/bin"))
SRC = pathlib.Path(os.environ.get("FIELDVOL_SOURCE_DIR", "."))

# A sphere of radius 0.5 with a smooth opacity, a colour ramp and a user attribute:
# small enough to voxelise and render in well under a second.
SPHERE = """
param r = 0.5
field D = length(p) - r
attribute heat
object ball {
  opacity = D < 0 ? 0.6 * (1 - length(p) / r) : 0
  red = 0.5 + 0.5 * x
  green = 0.25
  heat = 2 * x + y
}
scene = ball
camera { eye = (0, 0.4, 2.2)  look_at = (0, 0, 0)  fov = 35 }
light directional { direction = (-1, -1, -1) }
render { sampling_distance = 0.02  width = 40  height = 32  bounds = (-0.55, -0.55, -0.55, 0.55, 0.55, 0.55) }
"""


def run_cli(*args):
    """Runs a CLI from FIELDVOL_BIN quietly; fails the test on a non-zero exit."""
    proc = subprocess.run([str(BIN / args[0]), *map(str, args[1:])], capture_output=True, text=True)
    assert proc.returncode == 0, f"{args}: exit {proc.returncode}\n{proc.stderr}"
    return proc


def same_vdb_bytes(a, b):
    """Whether two .vdb files are byte for byte the same but for the UUID OpenVDB puts
    in every file's header (36 characters at offset 21: two runs of the CLI differ
    there and nowhere else)."""
    x, y = pathlib.Path(a).read_bytes(), pathlib.Path(b).read_bytes()
    assert x[:8] == y[:8] == b" BDV\0\0\0\0", "not .vdb files"
    return len(x) == len(y) and x[:21] + x[57:] == y[:21] + y[57:]


@pytest.fixture
def sphere_file(tmp_path):
    path = tmp_path / "sphere.cvg"
    path.write_text(SPHERE)
    return path
