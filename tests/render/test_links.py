"""Drawing the links of one patch of a hierarchical solution (issue 26)."""
import numpy as np
import pytest

from prosim.errors import RenderError
from prosim.hierarchical import solve
from prosim.render import draw_links, link_lines

from ..hierarchical.test_hierarchical import lit_cube


@pytest.fixture(scope="module")
def result():
    return solve(lit_cube(8, inner=0.3), eps=1e-3)


def test_a_patchs_links_carry_the_power_it_gathers(result):
    """The light of the lines drawn for a patch sums to what its leaves gather, A H (the
    red band, the brightest everywhere here), node links and cluster links together."""
    h, s = result.hierarchy, result.solution
    leaf_patch = h.patch[h.leaves]
    for patch in (0, 100, 300):
        lines, light = link_lines(result, patch)
        assert lines.shape == (len(light), 2, 3) and np.all(light >= 0)
        gathered = s.areas[leaf_patch == patch] @ s.irradiance[leaf_patch == patch, 0]
        assert light.sum() == pytest.approx(gathered, rel=1e-6)
    assert result.figures["cluster_links"] > 0


def test_draw_links_makes_a_picture_and_refuses_bad_patches(result, tmp_path):
    image = draw_links(result, 0, filename=tmp_path / "links.png", size=(160, 120))
    assert image.shape == (120, 160, 3) and image.max() > 0
    assert (tmp_path / "links.png").stat().st_size > 0
    for bad in (-1, 10 ** 6, 1.5):
        with pytest.raises(RenderError, match="patch"):
            draw_links(result, bad)
    with pytest.raises(RenderError, match="prosim.hierarchical.solve"):
        draw_links(result.solution, 0)
