"""The README's scene-writing guide: its snippets, run in order, make a scene file that
loads, has what the text says (a recess window of the sky's material, the table's
footprint gone from the floor, a two-sided glass pane) and runs with ``prosim run``."""
import re
from pathlib import Path

import numpy as np
import pytest

from prosim import make_patches
from prosim.cli import main
from prosim.scene import load_scene

README = Path(__file__).resolve().parents[1] / "README.md"


def guide_code() -> str:
    text = README.read_text()
    section = text[text.index("## Writing a scene"):]
    section = section[:section.index("\n## ", 1)]
    blocks = re.findall(r"```python\n(.*?)```", section, re.S)
    assert len(blocks) == 4
    return "\n\n".join(blocks)


@pytest.fixture(scope="module")
def scene_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("guide") / "my_room.py"
    path.write_text(guide_code())
    return path


def area(patches, name):
    k = [m.name for m in patches.materials].index(name)
    return patches.areas[patches.material == k].sum()


def test_the_guide_makes_the_scene_it_describes(scene_file):
    scene = load_scene(scene_file)
    patches = make_patches(scene, max_edge=0.5)
    # the recess: its back 1.2 x 1.0 and its four sides 5 cm deep, all sky, facing into
    # the room or across the recess
    assert area(patches, "sky") == pytest.approx(1.2 + 2 * 0.05 * (1.2 + 1.0), rel=1e-9)
    back = (patches.material == [m.name for m in patches.materials].index("sky")) & \
        np.isclose(patches.centroids[:, 0], -2.05)
    assert np.allclose(patches.normals[back], [1, 0, 0])
    # the floor lost the table's footprint; the room's walls lost the window's opening
    floor = np.isclose(patches.centroids[:, 2], 0) & (patches.normals[:, 2] > 0.99)
    assert patches.areas[floor].sum() == pytest.approx(16 - 1.2 * 0.8, rel=1e-9)
    # the screen: both sides, each 1.6 x 1.0
    assert area(patches, "glass") == pytest.approx(2 * 1.6 * 1.0, rel=1e-9)
    glass = patches.material == [m.name for m in patches.materials].index("glass")
    assert (patches.twin[glass] >= 0).all() and (patches.twin >= 0).sum() == glass.sum()
    # a parameter: the window moves with the wall
    assert load_scene(scene_file, size=5.0).vertices[:, 0].min() == pytest.approx(-2.55)


def test_the_guide_scene_runs(scene_file, tmp_path):
    assert main(["run", str(scene_file), "--out", str(tmp_path / "out"), "-k",
                 "resolution=16"]) == 0
    assert (tmp_path / "out" / "gouraud.png").stat().st_size > 0
