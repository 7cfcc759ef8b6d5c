"""The drift test's reader (issue 25): which numbers of a lesson's prose are figures, and
when a run backs one."""
import nbformat
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook, new_output

from prosim.lesson_figures import prose_figures, unbacked_figures


def ran(prose, source, printed):
    cell = new_code_cell(source)
    cell.outputs = [new_output("stream", name="stdout", text=printed)]
    return new_notebook(cells=[new_markdown_cell(prose), cell])


def test_figures_are_numbers_with_a_point_a_percent_or_two_digits():
    prose = ("Gauss-Seidel takes 16 steps, a ratio of 1.875, 3.7 % off, with 10 082 "
             "triangles. Lesson 8, exercise 2, equation (4) and Hanrahan (1991) are not "
             "figures; nor is $F = 0.1998$, `max_edge=0.25`, entry C-11 or 3 bands.")
    assert [f[0] for f in prose_figures(prose)] == ["16", "1.875", "3.7 %", "10 082"]


def test_a_figure_in_brackets_is_a_figure_but_a_point_or_an_equations_number_is_not():
    prose = ("0.612 rendered (0.609 predicted, 12 288 cells), equation (4), from "
             "(0.278, -0.8, 0.273); 10\u00a0082 with a non-breaking space.")
    assert [f[0] for f in prose_figures(prose)] == ["0.612", "0.609", "12 288", "10\u00a0082"]


def test_a_figure_is_backed_at_its_own_precision_in_any_of_the_usual_forms():
    def unbacked(prose, printed, source="x = 1"):
        return [u.split()[0] for u in unbacked_figures(ran(prose, source, printed))]

    assert unbacked("It takes 16 steps.", "steps: 16\n") == []
    assert unbacked("It takes 15 steps.", "steps: 16\n") == ["15"]      # the drift
    assert unbacked("It takes 16 steps.", "steps: 15.6\n") == []        # a mean rounds
    assert unbacked("A ratio of 2.0.", "ratio 1.875\n") == ["2.0"]
    assert unbacked("A ratio of 1.9.", "ratio 1.875\n") == []
    assert unbacked("3.7 % off.", "error 0.0368\n") == []               # a fraction
    assert unbacked("3.7 % off.", "error 0.0376\n") == ["3.7"]
    assert unbacked("6 % too much.", "ratio 1.06163\n") == []           # a ratio's excess
    assert unbacked("10 082 triangles.", "10082 triangles\n") == []
    assert unbacked("An error of 0.5 %.", "", source="check(x, y, rtol=5e-3)") == []
    assert unbacked("An error of 0.4 %.", "", source="check(x, y, rtol=5e-3)") == ["0.4"]
    assert unbacked("It takes 20 steps.", "fraction 0.2\n") == ["20"]    # no scaling by 100
    assert unbacked("A ratio of 0.37.", "ratio 37\n") == ["0.37"]         # unless a percent


def test_numbers_in_thousands_are_read_whole_and_only_where_they_start():
    from prosim.lesson_figures import _numbers

    found = {value for value, _ in _numbers("10 082 cells, 0.125 250 and 12345 678")}
    assert 10082 in found and 125250 not in found and 345678 not in found


def test_a_figure_from_elsewhere_is_named_with_its_source():
    prose = ("Hanrahan's table gives 59 % and 0.25.\n"
             "<!-- not from this run: 59 %, 0.25 (Hanrahan et al. 1991, table 1) -->")
    assert unbacked_figures(ran(prose, "x = 1", "")) == []
    assert len(unbacked_figures(ran(prose.split("\n")[0], "x = 1", ""))) == 2


def test_the_report_quotes_the_figure_in_its_sentence(tmp_path):
    notebook = ran("Jacobi converges in 15 steps here.", "print(16)", "16\n")
    path = tmp_path / "lesson.ipynb"
    nbformat.write(notebook, path)
    [line] = unbacked_figures(nbformat.read(path, 4))
    assert line.startswith("15 ") and "converges in 15 steps" in line


def test_a_readme_figure_is_backed_by_its_own_sections_code_tables_and_named_files(tmp_path):
    from prosim.lesson_figures import unbacked_readme_figures

    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / "run.txt").write_text(
        "# prosim pictures room: prosim run room, 2026-12-25: what it printed\n"
        "room: 2258 patches; 21.4 s in all; pictures in /tmp/tmp4k2j91/\n")
    (tmp_path / "limits.py").write_text("MAX_PIXELS = 8_192\n")
    readme = tmp_path / "README.md"
    readme.write_text(
        "# Title\n\n## Running\n\nIt meshes 2 258 patches in 21 s.\n"
        "<!-- figures from: docs/run.txt -->\n\n"
        "## Limits\n\nPictures are at most 8192 pixels, at `--patch-size 0.03` 0.03 of\n"
        "a metre, as the table says: 41 070 patches. Name files in\n"
        "`<!-- figures from: FILE -->` (in code: not a source).\n"
        "<!-- figures from: limits.py -->\n\n"
        "<!-- table: prosim bench scaling -->\n| n |\n|---|\n| 41 070 |\n<!-- end table -->\n\n"
        "## Elsewhere\n\nIt meshes 2 258 patches (the first section's file backs only it).\n"
        "```python\n# 9999 in a code block is no heading, and backs the block's section\n```\n")
    [line] = unbacked_readme_figures(readme)
    assert line.startswith("2 258 (in '## Elsewhere': '...## Elsewhere It meshes 2 258 patches")
    # the transcript's first line and its scratch folders' names back nothing
    readme.write_text(readme.read_text().replace("in 21 s.", "in 21 s, 25 days, 91 "
                                                 "times."))
    assert [u.split(" (")[0] for u in unbacked_readme_figures(readme)] == ["25", "91", "2 258"]
    readme.write_text(readme.read_text().replace("in 21 s, 25 days, 91 times.", "in 21 s."))
    (tmp_path / "docs" / "run.txt").write_text("room: 2258 patches; 22.6 s in all\n")
    assert [u.split(" (")[0] for u in unbacked_readme_figures(readme)] == ["21", "2 258"]
    (tmp_path / "docs" / "run.txt").unlink()
    assert "docs/run.txt (in '## Running': named as the figures' source, and not there)" in \
        unbacked_readme_figures(readme)


def test_no_figure_in_the_readmes_prose_drifts_from_what_it_names():
    """Every figure of the README's prose is one its section's code, bench tables or named
    files (a bench's transcript in docs/bench/, a picture recipe's in docs/pictures/, the
    source that sets a constant) give, or is named as from elsewhere."""
    from prosim.lesson_figures import unbacked_readme_figures
    from prosim.pictures import DOCS

    unbacked = unbacked_readme_figures(DOCS.parent / "README.md")
    assert not unbacked, ("README.md quotes figures nothing of their section gives (name "
                          "the file in '<!-- figures from: ... -->', or the source in "
                          "'<!-- not from this run: ... -->'):\n" + "\n".join(unbacked))
