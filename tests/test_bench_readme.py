"""README tables written by their benches (prosim.bench.readme, issue 25)."""
import pytest

import prosim.bench as bench
import prosim.bench.viewfactors as viewfactors
from prosim.bench.readme import replace_table, tables
from prosim.errors import ProsimError


def test_every_marked_table_in_the_readme_is_one_a_bench_writes():
    marked = tables()
    assert set(marked) == {marker for entries in bench.README_TABLES.values()
                           for marker, _, _ in entries}
    assert all(sum(line.startswith("| ") for line in block.splitlines()) >= 3
               for block in marked.values())          # a heading and two rows at least


def test_the_viewfactors_table_is_the_one_its_function_makes(monkeypatch):
    """The table's columns and its labels are the function's, so the README's block is what
    a run writes (its figures are the full run's, which takes minutes)."""
    monkeypatch.setattr(viewfactors, "_pyviewfactor", lambda: None)
    records = [{"case": "parallel plates", "triangles": 10082, "factor": 0.1998334,
                "error": 8.04e-6, "seconds": 2.681},
               {"case": "parallel plates", "triangles": 1152, "factor": 0.19989,
                "error": 7.0e-5, "seconds": 0.14, "pyviewfactor": 0.1998,
                "pyviewfactor error": 3.4e-11, "pyviewfactor seconds": 11.4},
               {"case": "plates shaded midway", "triangles": 200, "factor": 0.11, "error": 1e-4,
                "seconds": 0.05}]
    made = viewfactors.readme_table(records, 119.0)
    assert made.startswith("`prosim bench viewfactors`: 1 min 59 s here, ")
    assert "| parallel plates (C-11) | 10 082 | 0.199833 | 8.0e-6 | 2.68 | - | - |" in made
    assert "| parallel plates | 1 152 | 0.199890 | 7.0e-5 | 0.14 | 3.4e-11 | 11.40 |" in made
    assert "| plates shaded midway | 200 |" in made
    assert ("The largest error is 1.0e-4 (plates shaded midway, 200 triangles a surface); the "
            "slowest mesh of 5 000 triangles a surface or more took 2.7 s (parallel plates)"
            ) in " ".join(made.split())
    header = [line for line in made.splitlines() if line.startswith("| case")]
    assert header and header[0] in tables()["viewfactors"]


def test_a_table_replaces_only_what_its_markers_hold(tmp_path):
    readme = tmp_path / "README.md"
    readme.write_text("intro\n<!-- table: prosim bench viewfactors -->\nold\n"
                      "<!-- end table -->\nafter\n")
    replace_table("viewfactors", "| new |\n", readme)
    assert readme.read_text() == ("intro\n<!-- table: prosim bench viewfactors -->\n| new |\n"
                                  "<!-- end table -->\nafter\n")
    with pytest.raises(ProsimError, match="0 tables marked.*solvers"):
        replace_table("solvers", "| x |\n", readme)


def test_a_lost_end_marker_never_lets_a_table_eat_the_next(tmp_path):
    readme = tmp_path / "README.md"
    text = ("<!-- table: prosim bench viewfactors -->\nold\n\n"
            "<!-- table: prosim bench solvers -->\n| s |\n<!-- end table -->\n")
    readme.write_text(text)
    with pytest.raises(ProsimError, match="0 tables marked.*viewfactors"):
        replace_table("viewfactors", "| new |\n", readme)
    assert readme.read_text() == text


def test_readme_outside_a_checkout_is_named(tmp_path):
    with pytest.raises(ProsimError, match="source checkout.*clone"):
        replace_table("solvers", "| x |\n", tmp_path / "README.md")


def test_readme_refuses_quick_figures_and_benches_it_does_not_quote():
    with pytest.raises(ProsimError, match="leave out --quick"):
        bench.run("viewfactors", quick=True, readme=True)
    with pytest.raises(ProsimError, match="quotes no table of bench 'scenes'"):
        bench.run("scenes", readme=True)


def test_the_solvers_table_is_the_one_its_function_makes():
    import prosim.bench.solvers as solvers

    def record(scene, n, solver, seconds, steps, mib=10):
        return {"scene": scene, "patches": n, "solver": solver, "seconds": seconds,
                "steps": steps, "extra bytes": mib * 2 ** 20}

    records = [record("room", 2258, name, t, k) for name, t, k in (
        ("direct", 1.031, 1), ("cg", 0.24, 5), ("gauss_seidel", 0.45, 13), ("jacobi", 0.18, 27),
        ("southwell", 1.04, 12), ("progressive", 1.3, 273))]
    records += [record("room", 9639, name, t, k) for name, t, k in (
        ("direct", 28.5, 1), ("cg", 3.26, 6), ("gauss_seidel", 8.88, 16), ("jacobi", 2.42, 30),
        ("southwell", 40.9, 17), ("progressive", 30.5, 1586))]
    records[0]["extra bytes"] = 91 * 2 ** 20
    records[5]["unshot 0.1 seconds"] = 0.1412
    free = {"scene": "room", "patches": 21651, "shots": 57000, "seconds": 223.4,
            "peak bytes": 493 * 2 ** 20, "tol": 0.05}
    made = solvers.readme_table({"stored": records, "matrix free": free}, 300)
    assert "10 % unshot power after 0.14 s at 2 258 patches (room)" in " ".join(made.split())
    assert "to a relative residual of 1e-6;" in " ".join(made.split())
    assert ("`room` at 21 651 patches (the matrix would take 3.5 GiB): hemicube rows on demand, "
            "57 000 shots (3.9 ms each) to an unshot radiosity of 5 % in 223 s, the process "
            "peaking at 493 MiB") in " ".join(made.split())
    assert ("| room, 2 258 patches | 1.03 s, 91 MiB | 0.24 s, 5 steps | 0.45 s, 13 | "
            "**0.18 s**, 27 | 1.04 s, 12 | 1.3 s, 27 300 shots |") in made
    assert "| room, 9 639 | 28.5 s, 10 MiB | 3.26 s, 6 |" in made and "158 600 |" in made
    header = [line for line in made.splitlines() if line.startswith("| case")]
    assert header and header[0] in tables()["solvers"]


def test_the_peers_table_is_the_one_its_function_makes(monkeypatch):
    from types import SimpleNamespace

    import prosim.bench.peers as peers

    pyviewfactor = SimpleNamespace(__version__="1.1.0")      # an optional extra, not in CI
    monkeypatch.setattr(peers, "_pyviewfactor", lambda: pyviewfactor)

    def record(tool, case, n, seconds, entry, rows, **more):
        patches = 6 * n * n + (0 if case == "c" else 96)
        return {"tool": tool, "case": case, "n": n, "patches": patches,
                "seconds": seconds, "entry error": entry, "row-sum error": rows, **more}

    records = [{"tool": "pyviewfactor", "case": "a", "seconds": 0.1, "entry error": 1e-9,
                "compile seconds": 9.71},
               record("pyviewfactor", "c", 8, 2.0, 1e-7, 1e-7),
               record("pyviewfactor", "c", 16, 14.9, 9.2e-8, 9.2e-8),
               record("pyviewfactor", "d", 16, 17.4, 8.8e-4, 2.3e-2),
               record("prosim analytic", "c", 16, 2.01, 3.5e-14, 7.6e-14),
               record("prosim nishita order=2,side=row,tol=1e-07", "d", 16, 2.61, 1e-4, 5e-6),
               record("prosim nishita order=2,side=row,tol=1e-07", "c", 16, 0.75, 1.9e-9,
                      2.3e-7)]
    made = peers.readme_table(records, 75)
    assert f"| pyviewfactor {pyviewfactor.__version__} | 14.9 | 9.2e-8 | 9.2e-8 | 17.4 | " \
           "8.8e-4 | 2.3e-2 |" in made
    assert "| `analytic` | 2.01 | 3.5e-14 | 7.6e-14 | (ignores occlusion) |  |  |" in made
    assert '| `nishita` order 2, `side="row"` | 0.75 | 1.9e-9 | 2.3e-7 | 2.61 |' in made
    assert "compiled first (9.7 s, not counted)" in " ".join(made.split())
    header = [line for line in made.splitlines() if line.startswith("| tool")]
    assert header and header[0] in tables()["peers"]


def test_the_shadows_table_is_the_one_its_function_makes():
    from prosim.bench.hierarchical import shadows_table

    def record(scene, h, leaves, counts, areas):
        return {"section": "shadows", "scene": scene, "patch size": h, "parameter": 1e-4,
                "leaves": leaves, **{f"{c} leaves": n for c, n in zip(CLASSES, counts)},
                **{f"{c} median area": a for c, a in zip(CLASSES, areas)},
                "lit/penumbra median area": areas[0] / areas[1]}

    from prosim.hierarchical.shadows import CLASSES
    records = [record("room", 1.25, 6653, (969, 4890, 299), (0.00377, 0.00554, 0.0107)),
               record("angled_boxes", 1.0, 4936, (4476, 157, 43), (0.00399, 0.00628, 0.00863)),
               {"section": "scaling", "scene": "room"}]
    made = shadows_table(records, 80)
    for row in ("| `room` (h=1.25) | 1e-4 | 6 653 | 969 | 4 890 | 299 | 0.00377 | 0.00554 | "
                "0.0107 |", "| `angled_boxes` (h=1.0) | 1e-4 | 4 936 | 4 476 | 157 | 43 | "
                "0.00399 | 0.00628 | 0.00863 |"):
        assert row in made and row in tables()["hierarchical_shadows"]
    assert "a penumbra is 1.5 to 1.6 times the median lit leaf's" in " ".join(made.split())
