"""Arena files: the catalogue loads, bad files are rejected with the file, the key and the fix."""

from __future__ import annotations

import math

import pytest

from ethogram.errors import SpecError
from ethogram_world2d import Arena

GOOD = """
[arena]
name = "tiny"
width = 2.0
height = 1.5

[[obstacles]]
shape = "box"
x = 1.0
y = 0.75
w = 0.2
h = 0.2

[[blocks]]
x = 0.5
y = 0.5

[[regions]]
name = "home"
kind = "home"
shape = "circle"
x = 1.7
y = 1.2
radius = 0.2

[[starts]]
name = "a"
x = 0.3
y = 1.2
theta = 1.0
"""


def write(tmp_path, text):
    path = tmp_path / "arena.toml"
    path.write_text(text)
    return path


def test_a_good_file_loads_with_units_and_defaults(tmp_path):
    arena = Arena.from_toml(write(tmp_path, GOOD))
    assert (arena.name, arena.width, arena.height) == ("tiny", 2.0, 1.5)
    assert arena.blocks[0].shape.kind == "box" and arena.blocks[0].mass > 0
    assert arena.region("home").shape.contains(1.7, 1.3)
    assert arena.start("a").theta == 1.0
    assert arena.file == str(tmp_path / "arena.toml")


@pytest.mark.parametrize(("edit", "key", "fix"), [
    (("width = 2.0", "widht = 2.0"), "arena.widht", "did you mean 'width'"),
    (("height = 1.5", "height = -1.5"), "arena.height", "positive"),
    (("w = 0.2\nh = 0.2", "w = -0.2\nh = 0.2"), "obstacles[0].w", "positive"),
    (("x = 1.7\ny = 1.2\nradius = 0.2", "x = 1.9\ny = 1.2\nradius = 0.2"), "regions[0].x",
     "inside the arena"),
    (("shape = \"box\"\nx = 1.0", "shape = \"blob\"\nx = 1.0"), "obstacles[0].shape",
     "use one of"),
    (("kind = \"home\"", "kind = \"hoem\""), "regions[0].kind", "did you mean 'home'"),
    (("[[blocks]]\nx = 0.5", "[[blocks]]\ncolour = 1\nx = 0.5"), "blocks[0].colour",
     "did you mean 'color'"),
])
def test_bad_files_name_the_file_the_key_and_the_fix(tmp_path, edit, key, fix):
    old, new = edit
    assert old in GOOD
    path = write(tmp_path, GOOD.replace(old, new, 1))
    with pytest.raises(SpecError) as err:
        Arena.from_toml(path)
    assert err.value.key == key
    assert err.value.file == str(path)
    assert str(path) in str(err.value) and key in str(err.value)
    assert fix in str(err.value)


def test_overlapping_start_poses_are_rejected(tmp_path):
    text = GOOD + '\n[[starts]]\nname = "b"\nx = 0.4\ny = 1.2\n'
    with pytest.raises(SpecError) as err:
        Arena.from_toml(write(tmp_path, text))
    assert err.value.key == "starts[1].x"
    assert "overlaps start 'a'" in err.value.problem
    assert "move one of them apart" in err.value.fix


def test_an_object_outside_the_walls_is_rejected(tmp_path):
    text = GOOD.replace("x = 0.5\ny = 0.5", "x = 2.5\ny = 0.5")
    with pytest.raises(SpecError) as err:
        Arena.from_toml(write(tmp_path, text))
    assert err.value.key == "blocks[0].x" and "outside the walls" in err.value.problem


def test_malformed_toml_names_the_file(tmp_path):
    with pytest.raises(SpecError, match="malformed TOML"):
        Arena.from_toml(write(tmp_path, "[arena\nname = 1"))


def test_missing_arena_table():
    with pytest.raises(SpecError) as err:
        Arena.from_dict({"blocks": []}, file="x.toml")
    assert err.value.key == "arena"


def test_non_convex_polygon_is_rejected():
    data = {"arena": {"width": 2, "height": 2},
            "obstacles": [{"shape": "polygon", "x": 1, "y": 1,
                           "points": [[0, 0], [0.2, 0], [0.05, 0.05], [0, 0.2]]}]}
    with pytest.raises(SpecError) as err:
        Arena.from_dict(data, file="p.toml")
    assert err.value.key == "obstacles[0].points" and "convex" in err.value.problem


def test_shapes_contain_their_points():
    arena = Arena.from_dict({"arena": {"width": 3, "height": 3}, "regions": [
        {"name": "r", "shape": "box", "x": 1, "y": 1, "w": 1, "h": 0.2, "theta": math.pi / 2},
        {"name": "p", "shape": "polygon", "x": 2, "y": 2,
         "points": [[0, 0], [0.4, 0], [0, 0.4]]}]})
    box = arena.region("r").shape
    assert box.contains(1.0, 1.45) and not box.contains(1.45, 1.0)  # rotated by 90 degrees
    tri = arena.region("p").shape
    assert tri.contains(2.1, 2.1) and not tri.contains(2.3, 2.3)


def test_named_arena_unknown_name_suggests(ethogram_installed_pm):
    from ethogram.errors import UnknownComponentError

    with pytest.raises(UnknownComponentError, match="did you mean 'pen-multi'"):
        Arena.named("pen-mutli", ethogram_installed_pm)
