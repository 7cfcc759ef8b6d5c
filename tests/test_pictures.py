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
    written, printed = make_pictures(["room_preview"], tmp_path)
    assert written == tmp_path / "room_preview.png" and written.stat().st_size > 10_000
    assert printed == tmp_path / "pictures" / "room_preview.txt"
    assert printed.read_text().startswith("# prosim pictures room_preview: prosim preview room")
    with pytest.raises(ProsimError, match="room_preview.png exists.*--force"):
        make_pictures(["room_preview"], tmp_path)
    written.unlink()
    with pytest.raises(ProsimError, match="room_preview.txt exists.*--force"):
        make_pictures(["room_preview"], tmp_path)       # what it printed is not lost either
    make_pictures(["room_preview"], tmp_path, force=True)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["pictures", "room_preview.png"]


def test_what_a_run_recipe_prints_names_its_patches_and_seconds(tmp_path, monkeypatch):
    """The README quotes a run's patches and seconds from docs/pictures/NAME.txt."""
    import prosim.pictures as pictures

    def fake_run(scene, out, progress, **settings):
        out.mkdir(parents=True)
        (out / "gouraud.png").write_bytes(b"png")
        patches = type("P", (), {"n": 2258})()
        return {"stages": {"patches": (1.25, None), "solve": (2.5, 10)},
                "solution": type("S", (), {"patches": patches})()}

    monkeypatch.setattr(pictures, "run", fake_run)
    recipe = pictures.Recipe("fake", ("fake.png",), "prosim run fake", 0.1,
                             pictures._run("fake", {"gouraud.png": "fake.png"}))
    monkeypatch.setattr(pictures, "RECIPES", (recipe,))
    make_pictures(["fake"], tmp_path)
    assert (tmp_path / "pictures" / "fake.txt").read_text().splitlines()[1] == \
        "fake: 2258 patches; stages patches 1.2 s, solve 2.5 s; 3.8 s in all"


def test_the_design_recipe_runs_the_readmes_example():
    from prosim.pictures import DESIGN_COMMAND

    readme = " ".join((DOCS.parent / "README.md").read_text().split())
    assert f"`{DESIGN_COMMAND}`" in readme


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
