"""The course as a static site: ``prosim lessons build --out DIR``.

Every lesson runs as ``prosim lessons run`` runs it and becomes one HTML page (nbconvert's
``basic`` template inside a page of our own), with what its cells showed inline: figures
and animations as ``data:`` URIs, 3-D views as the self-contained HTML they are. Mathematics
is turned into MathML (latex2mathml), which a browser draws without a script, so the site
fetches nothing from anywhere: it works offline and from any folder or server. The index
links every page and each lesson's student copy (:func:`prosim.lessons.student_copy`) as
MyST markdown and as a notebook to download.

Layout of ``DIR``: ``index.html``, ``style.css``, ``NN_topic.html`` per lesson, and
``downloads/NN_topic.md`` and ``downloads/NN_topic.ipynb``.
"""
from __future__ import annotations

import html
import re
from pathlib import Path

from .errors import ProsimError
from .files import refuse_overwrite, write_text
from .lessons import FOLDER, execute, lessons, read, student_copy

STYLE = """\
body { font: 16px/1.55 system-ui, sans-serif; max-width: 54rem; margin: 0 auto;
       padding: 1rem 1.5rem 4rem; color: #1d1d1f; }
nav { display: flex; gap: 1.5rem; border-bottom: 1px solid #ddd; padding: .5rem 0;
      margin-bottom: 1rem; font-size: .95rem; }
a { color: #0b57d0; }
pre, code { font: 13.5px/1.45 ui-monospace, monospace; }
div.input_area pre { background: #f6f8fa; padding: .6rem .8rem; border-radius: 4px;
      overflow-x: auto; margin: 1rem 0 .3rem; }
div.output_subarea pre { padding: .1rem .8rem; overflow-x: auto; margin: .2rem 0; }
div.output_subarea img { max-width: 100%; height: auto; }
div.output_stderr pre { color: #8a6d00; }
p.widget-note { color: #555; font-style: italic; }
.prompt { display: none; }
a.anchor-link { visibility: hidden; margin-left: .3rem; text-decoration: none; }
h1:hover a.anchor-link, h2:hover a.anchor-link, h3:hover a.anchor-link { visibility: visible; }
math[display="block"] { margin: .8rem 0; overflow-x: auto; }
code.tex { color: #a00; }
table { border-collapse: collapse; } td, th { border: 1px solid #ddd; padding: .2rem .5rem; }
ol.lessons li { margin: .4rem 0; }
.downloads { font-size: .9rem; color: #555; }
"""

PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{title}</title>
<link rel="icon" href="data:,">
<link rel="stylesheet" href="style.css">
<style>{pygments}</style>
</head>
<body>
<nav>{nav}</nav>
<main>
{body}
</main>
</body>
</html>
"""


def tex_to_mathml(tex: str, display: bool) -> str:
    """MathML for a TeX formula; where latex2mathml cannot read it, the TeX as code (so a
    page never fails for one formula, and a test can find the ones left, class ``tex``)."""
    import latex2mathml.converter

    try:
        return latex2mathml.converter.convert(tex.strip(),
                                              display="block" if display else "inline")
    except Exception:          # latex2mathml raises many kinds for what it cannot parse
        return f'<code class="tex">{html.escape(tex)}</code>'


def _exporter():
    """nbconvert's HTML exporter (template ``basic``: the cells only, no scripts) whose
    markdown renderer writes MathML where nbconvert would leave TeX for MathJax."""
    from jinja2 import pass_context
    from nbconvert import HTMLExporter
    from nbconvert.filters.markdown_mistune import IPythonRenderer, MarkdownWithMath

    class MathMLRenderer(IPythonRenderer):
        def block_math(self, body):
            return tex_to_mathml(body, display=True)

        def inline_math(self, body):
            return tex_to_mathml(body, display=False)

        def latex_environment(self, name, body):
            return tex_to_mathml(f"\\begin{{{name}}}{body}\\end{{{name}}}", display=True)

    class SiteExporter(HTMLExporter):
        @pass_context
        def markdown2html(self, context, source):
            return MarkdownWithMath(renderer=MathMLRenderer(escape=False)).render(source)

    return SiteExporter(template_name="basic", exclude_input_prompt=True,
                        exclude_output_prompt=True)


def title(notebook) -> str:
    """The lesson's first markdown heading, without its hashes."""
    for cell in notebook.cells:
        if cell.cell_type == "markdown":
            found = re.search(r"^#\s+(.+)$", cell.source, re.M)
            if found:
                return found.group(1).strip()
    raise ProsimError("a lesson has no '# Title' heading in its markdown: give it one")


def _nav(pages: list[tuple[str, str]], k: int) -> str:
    links = ['<a href="index.html">Course index</a>']
    if k > 0:
        links.append(f'<a href="{pages[k - 1][0]}">&larr; {html.escape(pages[k - 1][1])}</a>')
    if k + 1 < len(pages):
        links.append(f'<a href="{pages[k + 1][0]}">{html.escape(pages[k + 1][1])} &rarr;</a>')
    links.append(f'<a href="downloads/{Path(pages[k][0]).stem}.md" download>student copy</a>')
    return " ".join(links)


def _pygments_css() -> str:
    from pygments.formatters import HtmlFormatter

    return HtmlFormatter().get_style_defs(".highlight")


def build(out, names=(), force: bool = False, executed: dict | None = None,
          folder: Path = FOLDER) -> list[Path]:
    """Run the lessons and write the course site into the folder ``out``.

    Parameters
    ----------
    out : folder of the site; one holding an earlier site (an ``index.html``) is refused
        unless ``force``.
    names : only the lessons whose file names hold one of these (all when empty).
    executed : lessons already run, by file stem (notebooks as :func:`prosim.lessons.read`
        gives them, after :func:`prosim.lessons.execute`): used instead of running them again.
    folder : where the lessons are.

    Returns
    -------
    The pages written, the index first.
    """
    import jupytext
    import nbformat

    out = Path(out)
    refuse_overwrite(out / "index.html", force, "a course site",
                     instead="give another --out")
    chosen = [p for p in lessons(folder) if not names or any(n in p.stem for n in names)]
    if not chosen:
        raise ProsimError(f"no lesson's name holds any of {list(names)}; "
                          f"the lessons are {[p.stem for p in lessons(folder)]}")
    (out / "downloads").mkdir(parents=True, exist_ok=True)
    executed = executed or {}
    notebooks = []
    for path in chosen:
        notebook = executed.get(path.stem)
        if notebook is None:
            notebook = read(path)
            print(f"{path.name}: {execute(path, notebook=notebook):.1f} s", flush=True)
        notebooks.append(notebook)
        copy = student_copy(path.read_text())
        write_text(out / "downloads" / path.name, copy)
        write_text(out / "downloads" / f"{path.stem}.ipynb",
                   nbformat.writes(jupytext.reads(copy, fmt="md:myst")))
    pages = [(f"{p.stem}.html", title(nb)) for p, nb in zip(chosen, notebooks)]
    exporter, pygments = _exporter(), _pygments_css()
    write_text(out / "style.css", STYLE)
    written = []
    for k, (notebook, (name, heading)) in enumerate(zip(notebooks, pages)):
        body, _ = exporter.from_notebook_node(without_widgets(notebook))
        written.append(write_text(out / name, PAGE.format(
            title=html.escape(heading), pygments=pygments, nav=_nav(pages, k), body=body)))
    written.insert(0, write_text(out / "index.html", PAGE.format(
        title="PROSIM: the course", pygments="", nav="<b>PROSIM</b>", body=_index(pages))))
    return written


WIDGET = "application/vnd.jupyter.widget-view+json"
WIDGET_NOTE = ('<p class="widget-note">In Jupyter, sliders here draw the result below again '
               '(download the student copy); this page shows it at their first values.</p>')


def without_widgets(notebook):
    """A copy of a run notebook whose widget outputs (sliders, which need a kernel, and
    whose HTML would call a script library from a CDN) are a note saying what they do."""
    import copy

    notebook = copy.deepcopy(notebook)
    notebook.metadata.pop("widgets", None)
    for cell in notebook.cells:
        for output in cell.get("outputs", []):
            if WIDGET in output.get("data", {}):
                output["data"] = {"text/html": WIDGET_NOTE}
    return notebook


def _index(pages: list[tuple[str, str]]) -> str:
    """The index page's body: every lesson linked, with its student copy's downloads."""
    items = "\n".join(
        f'<li><a href="{name}">{html.escape(heading)}</a> <span class="downloads">'
        f'student copy: <a href="downloads/{Path(name).stem}.md" download>markdown</a>, '
        f'<a href="downloads/{Path(name).stem}.ipynb" download>notebook</a></span></li>'
        for name, heading in pages)
    return (f"<h1>PROSIM: the course</h1>\n<p>{len(pages)} lessons on the radiosity "
            "method, each run as it stands in <code>lessons/</code>. A student copy has the "
            "solutions taken out: its check cells fail until the answers are right.</p>\n"
            f'<ol class="lessons">\n{items}\n</ol>')
