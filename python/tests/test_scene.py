"""Scene.load / Scene.parse: what a scene holds, params, and scene errors carrying
file, line and column."""
import pytest

import fieldvol
from conftest import SPHERE, SRC


def test_load_bundled_scene():
    scene = fieldvol.Scene.load(SRC / "data/scenes/fig1a.cvg")
    assert {"top", "bottom"} <= set(scene.objects)
    assert "F" in scene.fields
    assert scene.params["a"] == 0.25
    assert scene.root.attributes[0] == "opacity"
    assert "geometry" in scene.object("top").attributes


def test_params_override_like_set():
    assert fieldvol.Scene.parse(SPHERE).params["r"] == 0.5
    scene = fieldvol.Scene.parse(SPHERE, params={"r": 0.3})
    assert scene.params["r"] == 0.3
    # the override reaches the fields: just inside the new radius D < 0
    d = scene.field("D").values([[0.29, 0, 0], [0.31, 0, 0]])
    assert d[0] < 0 < d[1]


def test_scene_error_has_file_line_column(tmp_path):
    path = tmp_path / "bad.cvg"
    path.write_text("param a = 1\nfield F = a + nope\nobject o { opacity = F }\n")
    with pytest.raises(fieldvol.SceneError) as info:
        fieldvol.Scene.load(path)
    e = info.value
    assert isinstance(e, ValueError)
    assert e.file == str(path)
    assert (e.line, e.column) == (2, 15)
    assert "nope" in e.message
    assert f"{path}:2:15: error:" in str(e)  # the CLI's diagnostic, with the caret
    assert "^" in str(e)


def test_parse_error_names_the_given_path():
    with pytest.raises(fieldvol.SceneError) as info:
        fieldvol.Scene.parse("object o { opacity = (1 + }\n", path="inline.cvg")
    assert info.value.file == "inline.cvg"
    assert info.value.line == 1


def test_unknown_param_override():
    with pytest.raises(fieldvol.SceneError, match="nosuch"):
        fieldvol.Scene.parse(SPHERE, params={"nosuch": 1})


def test_bad_params_type():
    with pytest.raises(TypeError, match="params"):
        fieldvol.Scene.parse(SPHERE, params=[("r", 1)])
    with pytest.raises(TypeError, match="bool"):
        fieldvol.Scene.parse(SPHERE, params={"r": True})


def test_missing_file(tmp_path):
    with pytest.raises(ValueError, match="nothere.cvg"):
        fieldvol.Scene.load(tmp_path / "nothere.cvg")


def test_unknown_object_and_field():
    scene = fieldvol.Scene.parse(SPHERE)
    with pytest.raises(ValueError, match="no object 'bal'.*ball"):
        scene.object("bal")
    with pytest.raises(ValueError, match="no named field 'E'.*D"):
        scene.field("E")
    with pytest.raises(ValueError, match="has no field 'temperature'.*heat"):
        scene.object("ball").field("temperature")
