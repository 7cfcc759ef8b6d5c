"""The README's pictures (prosim.pictures): each has a recipe that makes it again, and the
recipes refuse to overwrite what is there unless told."""
import re

import pytest

from prosim.errors import ProsimError
from prosim.pictures import DOCS, RECIPES, chosen, make_pictures


def test_every_picture_in_docs_and_the_readme_has_a_recipe():
    made = {f for r in RECIPES for f in r.files}
    assert {p.name for p in DOCS.glob("*.png")} == made
    shown = set(re.findall(r"docs/([\w.]+\.png)", (DOCS.parent / "README.md").read_text()))
    assert shown and shown <= made
    assert len(made) == sum(len(r.files) for r in RECIPES)      # no picture made twice


def test_a_recipe_writes_its_picture_and_refuses_to_overwrite_it(tmp_path):
    [written] = make_pictures(["room_preview"], tmp_path)
    assert written == tmp_path / "room_preview.png" and written.stat().st_size > 10_000
    with pytest.raises(ProsimError, match="room_preview.png exists.*--force"):
        make_pictures(["room_preview"], tmp_path)
    make_pictures(["room_preview"], tmp_path, force=True)
    assert [p.name for p in tmp_path.iterdir()] == ["room_preview.png"]   # no scratch left


def test_an_unknown_recipe_is_named_with_the_known_ones():
    with pytest.raises(ProsimError, match="no picture recipe matches.*room_preview"):
        chosen(["kitchen"])


def test_a_name_picks_its_own_recipe_before_those_that_hold_it():
    assert [r.name for r in chosen(["room"])] == ["room"]
    assert [r.name for r in chosen(["hierarchical"])] == ["hierarchical_shadows"]
    assert {r.name for r in chosen(["room_p"])} == {"room_preview", "room_pareto"}


def test_quick_pictures_never_go_into_docs(monkeypatch):
    monkeypatch.setenv("PROSIM_QUICK", "1")
    with pytest.raises(ProsimError, match="full settings: unset PROSIM_QUICK"):
        make_pictures(["room_preview"], force=True)
