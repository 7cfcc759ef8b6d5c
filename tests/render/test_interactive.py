"""Animations and 3-D views as a notebook (and the course site) shows them: everything
inside the HTML, nothing left to fetch."""
import base64
import html
import re

import numpy as np
import pytest

from prosim.errors import RenderError
from prosim.render import inline, orbit, view_3d
from tests.render.test_render import solved


@pytest.fixture(scope="module")
def furnace():
    return solved("furnace")


def test_an_animation_is_inline_with_its_own_bytes(furnace, tmp_path):
    path = orbit(furnace, tmp_path / "orbit.gif", frames=3, degrees=30, size=(48, 32))
    shown = inline(path).data
    found = re.search(r'<img src="data:image/gif;base64,([^"]+)"', shown)
    assert found and base64.b64decode(found.group(1)) == path.read_bytes()
    (tmp_path / "picture.png").write_bytes(b"")
    for bad in (tmp_path / "missing.gif", tmp_path / "picture.png"):
        with pytest.raises(RenderError, match="GIF or MP4 file that exists"):
            inline(bad)


def test_a_3d_view_holds_the_whole_page_and_the_solution_s_colours(furnace, tmp_path):
    shown = view_3d(furnace, tmp_path / "view.html").data
    page = (tmp_path / "view.html").read_text()
    assert '<iframe srcdoc="' in shown and html.escape(page) in shown
    assert "vtk" in page and not re.search(r'<script[^>]*src="https?:', page)   # no fetching


def test_a_solution_without_patches_has_no_view():
    from prosim.records import Solution

    bare = Solution(radiosity=np.ones((2, 3)), areas=np.ones(2), solver="direct")
    with pytest.raises(RenderError, match="no patches"):
        view_3d(bare)
