"""The course site (prosim lessons build): pages with their outputs inline, math as MathML,
student copies to download, nothing overwritten; and every page opened in headless Chromium
(Debian's package, driven by Playwright) with no console error, every image loaded, every
3-D view drawn and every page linked from the index."""
import functools
import http.server
import os
import re
import shutil
import subprocess
import threading
import urllib.request

import pytest

from prosim import site
from prosim.errors import ProsimError
from prosim.lessons import lessons
from tests.helpers import LESSON_HEADER

CHROMIUM = "/usr/bin/chromium"

TINY = LESSON_HEADER + '''# Lesson 1: a tiny lesson

In a furnace $B = E / (1 - \\rho)$, and every row sums to one:

$$\\sum_j F_{ij} = 1$$

```{code-cell} python
import matplotlib.pyplot as plt
print("radiosity", 2.0)
plt.plot([0, 1], [0, 1]);
```

```{code-cell} python
# BEGIN SOLUTION
answer = 42
# END SOLUTION
assert answer == 42
```
'''


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    folder = tmp_path_factory.mktemp("lessons")
    (folder / "01_tiny.md").write_text(TINY)
    out = tmp_path_factory.mktemp("site") / "site"
    return folder, out, site.build(out, folder=folder)


def test_a_page_holds_the_lesson_its_outputs_and_its_math(tiny):
    folder, out, pages = tiny
    assert [p.name for p in pages] == ["index.html", "01_tiny.html"]
    page = (out / "01_tiny.html").read_text()
    assert "<title>Lesson 1: a tiny lesson</title>" in page
    assert "radiosity 2.0" in page                          # a printed output
    assert re.search(r'<img [^>]*src="data:image/png;base64,', page)    # the figure, inline
    assert page.count("<math") == 2 and 'display="block"' in page
    assert "\\rho" not in page.split("<main>")[1] and 'class="tex"' not in page
    assert 'href="style.css"' in page and (out / "style.css").exists()
    index = (out / "index.html").read_text()
    assert 'href="01_tiny.html"' in index and 'href="downloads/01_tiny.ipynb"' in index


def test_student_copies_to_download_have_no_solutions(tiny):
    import nbformat

    _, out, _ = tiny
    copy = (out / "downloads" / "01_tiny.md").read_text()
    assert "answer = 42" not in copy and "Your answer here" in copy
    notebook = nbformat.read(out / "downloads" / "01_tiny.ipynb", as_version=4)
    assert not any("answer = 42" in cell.source for cell in notebook.cells)
    assert sum(cell.cell_type == "code" for cell in notebook.cells) == 2


def test_an_earlier_site_is_kept_unless_forced_and_bad_names_are_named(tiny, tmp_path):
    folder, out, _ = tiny
    before = (out / "index.html").read_text()
    with pytest.raises(ProsimError, match="index.html exists.*--out.*--force"):
        site.build(out, folder=folder)
    assert (out / "index.html").read_text() == before
    with pytest.raises(ProsimError, match="no lesson's name holds.*01_tiny"):
        site.build(tmp_path / "other", names=["nope"], folder=folder)
    (folder / "02_untitled.md").write_text(TINY.replace("# Lesson 1: a tiny lesson", ""))
    try:
        with pytest.raises(ProsimError, match="no '# Title' heading"):
            site.build(tmp_path / "third", names=["02"], folder=folder)
    finally:
        (folder / "02_untitled.md").unlink()


def test_a_formula_latex2mathml_cannot_read_stays_visible_as_tex():
    assert site.tex_to_mathml("x^2", display=False).startswith("<math")
    assert site.tex_to_mathml("\\frac{1}{", display=False) == '<code class="tex">\\frac{1}{</code>'


def chromium() -> str:
    """Debian's chromium, installed with apt-get where it is missing and can be (as root);
    otherwise the test is skipped, saying why."""
    if not os.path.exists(CHROMIUM):
        if shutil.which("apt-get") is None or os.geteuid() != 0:
            pytest.skip(f"no {CHROMIUM}, and apt-get cannot install it here (not Debian, "
                        "or not root): apt-get install -y chromium")
        for command in (["apt-get", "install", "-y", "-q", "chromium"],
                        ["sh", "-c", "apt-get update -q && apt-get install -y -q chromium"]):
            try:
                if subprocess.run(command, capture_output=True, timeout=300).returncode == 0:
                    break
            except subprocess.TimeoutExpired:      # no package mirror answering: skip below
                continue
    if not os.path.exists(CHROMIUM):
        pytest.skip(f"apt-get could not install chromium ({CHROMIUM} is missing)")
    return CHROMIUM


@pytest.fixture(scope="module")
def served(tmp_path_factory, executed_lessons):
    """The whole course site, served on localhost: (base URL, folder)."""
    out = tmp_path_factory.mktemp("course") / "site"
    site.build(out, executed=executed_lessons)
    handler = functools.partial(Quiet, directory=str(out))
    server = Server(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    yield f"http://127.0.0.1:{server.server_address[1]}", out
    server.shutdown()


class Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


class Server(http.server.ThreadingHTTPServer):
    def handle_error(self, request, client_address):
        pass              # a browser that drops a connection it no longer needs is no error


def test_every_page_opens_in_chromium_with_its_images_and_views(served):
    path = chromium()
    sync_api = pytest.importorskip("playwright.sync_api", reason="pip install playwright")
    base, out = served
    names = [p.stem + ".html" for p in lessons()]
    problems, views, animations = [], 0, 0
    with sync_api.sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=path)
        page = browser.new_page()
        page.on("console", lambda m: problems.append(f"{page.url}: console {m.type}: {m.text}")
                if m.type == "error" else None)
        page.on("pageerror", lambda e: problems.append(f"{page.url}: {e}"))
        page.on("requestfailed", lambda r: problems.append(f"{page.url}: failed {r.url[:80]}"))
        page.goto(f"{base}/index.html")
        linked = page.eval_on_selector_all("a", "as => as.map(a => a.getAttribute('href'))")
        assert set(names) <= set(linked), f"not linked from the index: {set(names) - set(linked)}"
        for name in ["index.html"] + names:
            page.goto(f"{base}/{name}", wait_until="load")
            images = page.eval_on_selector_all(
                "img", "is => is.map(i => [i.src.slice(0, 30), i.complete && i.naturalWidth > 0])")
            problems += [f"{name}: image {src} not loaded" for src, ok in images if not ok]
            animations += sum(src.startswith("data:image/gif") for src, _ in images)
            for frame in page.frames[1:]:             # 3-D views: vtk.js draws a canvas
                frame.wait_for_selector("canvas", timeout=30_000)
                views += 1
            if name != "index.html":
                assert images, f"{name} shows no figure"
                assert page.locator("math").count() > 0, f"{name}: no formula drawn as MathML"
                assert page.locator("code.tex").count() == 0, f"{name}: TeX left unread"
            for href in page.eval_on_selector_all("a[href]", "as => as.map(a => a.href)"):
                if href.startswith(base) and "#" not in href:
                    with urllib.request.urlopen(href) as answer:
                        assert answer.status == 200, f"{name}: broken link {href}"
        browser.close()
    assert not problems, "\n".join(problems)
    assert views >= 1 and animations >= 2, (views, animations)


def test_a_slider_becomes_a_note_on_its_page_and_its_notebook_keeps_it():
    from nbformat.v4 import new_code_cell, new_notebook, new_output

    cell = new_code_cell("play(draw, rho=FloatSlider())")
    cell.outputs = [new_output("display_data", data={
        "text/plain": "HBox(children=(FloatSlider(value=0.9),))",
        site.WIDGET: {"version_major": 2, "version_minor": 0, "model_id": "abc"}}),
        new_output("display_data", data={"text/plain": "the first drawing"})]
    notebook = new_notebook(cells=[cell], metadata={"widgets": {"state": {}}})
    page = site.without_widgets(notebook)
    assert page.cells[0].outputs[0]["data"] == {"text/html": site.WIDGET_NOTE}
    assert page.cells[0].outputs[1]["data"] == {"text/plain": "the first drawing"}
    assert "widgets" not in page.metadata
    assert site.WIDGET in notebook.cells[0].outputs[0]["data"] and "widgets" in notebook.metadata
