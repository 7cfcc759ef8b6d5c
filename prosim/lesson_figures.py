"""Figures a lesson's or the README's prose quotes, held against what their runs printed
(issue 25: figures that cannot drift).

A *figure* is a number in the prose (markdown cells, outside inline code, math, links and
HTML comments) that has a decimal point, a percent sign or at least two digits: "0.2395",
"3.7 %", "16 steps". Section numbers, equation numbers "(4)", a point's coordinates
"(0.5, 1, 2)", years and the like are not figures (:data:`NOT_FIGURES`, :data:`HIDDEN`).
A figure is *backed* when a number the run printed, or a number in a code cell's source
(a knob set there, or a value a check asserts), rounds to it at the figure's own
precision: "3.7 %" is backed by 3.74, by 0.0368 (a fraction) and by 3.65, not by 3.76
(only a percent is read as a fraction too). An integer is backed only by the same integer,
or by a printed decimal that rounds to it.

A figure that is not from this run (a value from the literature, a figure of another
machine) is named in the same cell by a comment that says where it comes from::

    <!-- not from this run: 0.5 %, 59 % (Hanrahan et al. 1991, table 1) -->

The README has no run of its own: :func:`unbacked_readme_figures` holds each section's
figures against the numbers of its code (blocks and inline), of its tables that benches
write, and of the files its ``<!-- figures from: docs/bench/adaptive.txt,
prosim/render/views.py -->`` comments name: what a bench's ``--readme`` run or ``prosim
pictures`` printed, kept under docs/, or the source that sets a constant the prose quotes.
"""
from __future__ import annotations

import re
from pathlib import Path

from .bench.readme import BLOCK          # a table a bench writes into the README

# a number as the prose writes it: 10 082 (a space, or a thin or non-breaking one, between
# thousands)
THOUSANDS = r"\d{1,3}(?:[ \u00a0\u202f]\d{3})+"
NUMBER = re.compile(
    r"(?<![\w.^_{\-−/])"                         # not inside a word, an exponent or a name
    r"([-−]?(?:" + THOUSANDS + r"|\d+)(?:\.\d+)?(?:e[-−+]?\d+)?)"
    r"(?![\w.]*\d)(?![\w(])"                     # not the start of a word or a call
    r"(\s?%)?")
NOT_FIGURES = re.compile(
    r"(?:lesson|lessons|exercise|exercises|equation|equations|section|sections|issue|chapter|"
    r"page|pages|pp\.|ch\.|table|figure|version|step|C-|lines?)\s*$", re.I)
YEAR = re.compile(r"^(1[89]\d\d|20\d\d)$")
HIDDEN = [re.compile(p, re.S) for p in (
    r"<!--.*?-->", r"```.*?```", r"\$\$.*?\$\$", r"\$[^$\n]+\$", r"`[^`\n]+(?:\n[^`\n]+)?`",
    r"\]\([^)]*\)", r"https?://\S+", r"\{[a-z]+\}`[^`]*`",
    r"\(\d+[a-z]?\)",                                        # an equation's number: (4)
    r"\((?:\s*[-−]?\d+(?:\.\d+)?\s*,)+\s*[-−]?\d+(?:\.\d+)?\s*\)")]  # a point: (0.5, 1, 2)
EXEMPT = re.compile(r"<!--\s*not from this run:(.*?)-->", re.S)
ANY_NUMBER = re.compile(r"[-−]?\d+(?:\.\d+)?(?:[eE][-−+]?\d+)?")


def _value(text: str) -> tuple[float, float, bool]:
    """A figure's value, the half-width of its rounding and whether it is an integer."""
    text = re.sub(r"[ \u00a0\u202f]", "", text.replace("−", "-"))
    mantissa, _, exponent = text.partition("e")
    decimals = len(mantissa.partition(".")[2])
    scale = 10.0 ** int(exponent) if exponent else 1.0
    return float(text), 0.5 * 10.0 ** -decimals * scale, "." not in mantissa and not exponent


def prose_figures(markdown: str) -> list[tuple[str, float, float, bool, bool]]:
    """The figures of one markdown cell: (text, value, half-width, integer, percent) each."""
    return [figure for _, figure in _figures_at(markdown)]


def _context(markdown: str, at: int, figure: str) -> str:
    """The words around a figure at ``at``, for a report."""
    return " ".join(markdown[max(0, at - 50):at + len(figure) + 30].split())


def _figures_at(markdown: str) -> list[tuple[int, tuple[str, float, float, bool, bool]]]:
    """The figures of one markdown cell, each with where it starts."""
    exempt = {m.strip() for e in EXEMPT.findall(markdown)
              for m in re.split(r"[,;]", e.split("(")[0])}
    text = markdown
    for pattern in HIDDEN:
        text = pattern.sub(lambda m: " " * len(m.group(0)), text)
    found = []
    for match in NUMBER.finditer(text):
        number, percent = match.group(1), bool(match.group(2))
        digits = re.sub(r"\D", "", number.partition("e")[0])
        if not (percent or "." in number or len(digits.lstrip("0")) >= 2):
            continue
        if YEAR.match(number) or NOT_FIGURES.search(text[max(0, match.start() - 12):match.start()]):
            continue
        if match.group(0).strip() in exempt or number in exempt:
            continue
        value, half, integer = _value(number)
        found.append((match.start(), (match.group(0).strip(), value, half, integer, percent)))
    return found


def _printed(notebook) -> tuple[list[tuple[float, bool]], list[tuple[float, bool]]]:
    """The numbers the run printed and the numbers in the code: (value, integer) each."""
    printed, sources = [], []
    for cell in notebook.cells:
        if cell.cell_type != "code":
            continue
        sources += _numbers(cell.source)
        for out in cell.get("outputs", []):
            text = out.get("text", "") if out.get("output_type") == "stream" else \
                out.get("data", {}).get("text/plain", "")
            printed += _numbers(text if isinstance(text, str) else "".join(text))
    return printed, sources


def _backs(figure, number) -> bool:
    _, value, half, integer, percent = figure
    y, y_integer = number
    for scale in ((100.0, 1.0) if percent else (1.0,)):       # 3.7 % is 0.037, or 3.7
        if integer and y_integer:
            if abs(y) * scale == abs(value):
                return True
        elif abs(abs(y * scale) - abs(value)) <= half * (1 + 1e-9) + 1e-12 * abs(value):
            return True
    # "6 % too much" is backed by a ratio of 1.06 (or 0.94)
    return percent and not y_integer and abs(100 * abs(y - 1) - abs(value)) <= half * (1 + 1e-9)


def unbacked_figures(notebook) -> list[str]:
    """The figures of a run lesson's prose that nothing it printed or set backs, as
    "figure (in '...context...')" lines; empty when none drifted."""
    printed, sources = _printed(notebook)
    numbers = printed + sources
    out = []
    for cell in notebook.cells:
        if cell.cell_type != "markdown":
            continue
        for at, figure in _figures_at(cell.source):
            if not any(_backs(figure, n) for n in numbers):
                out.append(f"{figure[0]} (in '...{_context(cell.source, at, figure[0])}...')")
    return out


FIGURES_FROM = re.compile(r"<!--\s*figures from:(.*?)-->", re.S)
CODE = re.compile(r"```.*?```|`[^`\n]+(?:\n[^`\n]+)?`", re.S)
HEADING = re.compile(r"^#{1,4} .*$", re.M)
GROUPED = re.compile(r"(?<![\d.])[-−]?" + THOUSANDS + r"(?!\d)(?:\.\d+)?")
# what a kept transcript holds that is no figure: its first line (the command and the date)
# and the scratch folders' names a run printed
TRANSCRIPT_NOISE = re.compile(r"\A# [^\n]*: what it printed\n|/tmp/\S*")


def _numbers(text: str) -> list[tuple[float, bool]]:
    """Every number of ``text`` (value, integer): each as written, and "10 082" also whole."""
    text = text.replace("_", "")
    found = [(float(t.replace("−", "-")), not re.search(r"[.eE]", t))
             for t in ANY_NUMBER.findall(text)]
    return found + [(float(re.sub(r"\s", "", t).replace("−", "-")), "." not in t)
                    for t in GROUPED.findall(text)]


def _sections(markdown: str) -> list[tuple[str, str]]:
    """(heading, text up to the next heading) for each section; headings inside code
    blocks are not headings."""
    masked = CODE.sub(lambda m: re.sub(r"#", " ", m.group(0)), markdown)
    starts = [0] + [m.start() for m in HEADING.finditer(masked)] + [len(markdown)]
    return [(markdown[a:b].partition("\n")[0], markdown[a:b])
            for a, b in zip(starts, starts[1:]) if b > a]


def unbacked_readme_figures(readme: Path) -> list[str]:
    """The figures of the README's prose that nothing of their section backs: its code,
    its bench tables, the files it names as ``<!-- figures from: a, b -->`` (paths from
    the README's folder). As "figure (in '## heading': '...context...')" lines; a named
    file that is not there is reported too."""
    readme = Path(readme)
    out = []
    for heading, section in _sections(readme.read_text()):
        backing = _numbers(" ".join(m.group(0) for m in BLOCK.finditer(section)))
        prose = BLOCK.sub(" ", section)
        backing += _numbers(" ".join(CODE.findall(prose)))
        for names in FIGURES_FROM.findall(CODE.sub(" ", prose)):     # not one in code
            for name in filter(None, (n.strip() for n in names.split(","))):
                path = readme.parent / name
                if not path.is_file():
                    out.append(f"{name} (in {heading!r}: named as the figures' source, "
                               "and not there)")
                    continue
                backing += _numbers(TRANSCRIPT_NOISE.sub(" ", path.read_text()))
        for at, figure in _figures_at(prose):
            if not any(_backs(figure, n) for n in backing):
                out.append(f"{figure[0]} (in {heading!r}: "
                           f"'...{_context(prose, at, figure[0])}...')")
    return out
