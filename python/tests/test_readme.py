"""The README's Python example runs as written (from a directory where data/ is the
repository's), and the module imports the way the README says."""
import os
import pathlib
import re
import subprocess
import sys

from conftest import SRC


def readme_example():
    text = (SRC / "README.md").read_text()
    section = text[text.index("\n## Python\n"):]
    section = section[:section.index("\n## ", 1)]
    blocks = re.findall(r"```python\n(.*?)```", section, re.S)
    assert len(blocks) == 1, "the Python section has one python block"
    return blocks[0]


def test_readme_example_runs(tmp_path):
    (tmp_path / "data").symlink_to(SRC / "data")
    (tmp_path / "example.py").write_text(readme_example())
    proc = subprocess.run([sys.executable, "example.py"], cwd=tmp_path, capture_output=True,
                          text=True, env=dict(os.environ), timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert (tmp_path / "fig1a.vdb").stat().st_size > 0
    assert (tmp_path / "fig1a-indirect.png").stat().st_size > 0
    assert "<string> 1 22 unknown name 'nope'" in proc.stdout  # the SceneError's attributes
