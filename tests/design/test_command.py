"""``prosim design``: the targets met, the report and pictures written, bad input named."""
import imageio.v3 as imageio

import prosim
from prosim.cli import main
from prosim.render.exposure import SHARE, white_share

ARGS = ["design", "room", "--part", "desk=wood,up,z=0.7:0.8", "--at-least", "desk=400",
        "--uniformity", "desk=0.6", "--vary", "luminaire", "--vary", "bulb", "--lighten",
        "walls", "--algorithm", "SLSQP", "--resolution", "16"]


def test_design_meets_the_targets_and_shows_before_and_after(tmp_path, capsys):
    out = tmp_path / "design"
    assert main(ARGS + ["--out", str(out)]) == 0
    report = (out / "report.md").read_text()
    rows = {line.split("|")[1].strip(): [float(v) for v in line.split("|")[2:4]]
            for line in report.splitlines() if line.startswith("| desk")}
    before, after = rows["desk mean lux"]
    assert after >= 400 * (1 - 1e-4) and before < 400
    assert rows["desk min / mean"][1] >= 0.6 - 1e-4      # the true ratio, not the smooth one
    # one exposure for both, the rule's for the brighter: no more than its share of the
    # lit pixels white in either (the after picture once lost its walls and lampshade)
    patches = prosim.make_patches(prosim.load_scene("room"))
    for picture in ("before.png", "after.png"):
        image = imageio.imread(out / picture)[..., :3]
        assert white_share(patches, patches.camera, image) <= SHARE, picture
    assert main(ARGS + ["--out", str(out)]) == 2
    assert "already holds a design" in capsys.readouterr().err


def test_design_names_what_is_wrong(tmp_path, capsys):
    assert main(["design", "room", "--at-least", "desk=400", "--vary", "luminaire",
                 "--out", str(tmp_path / "a")]) == 2
    assert "no part named 'desk'" in capsys.readouterr().err
    assert main(["design", "room", "--part", "desk=wood,up", "--at-least", "desk=400",
                 "--vary", "walls", "--out", str(tmp_path / "b")]) == 2
    assert "emits nothing" in capsys.readouterr().err
