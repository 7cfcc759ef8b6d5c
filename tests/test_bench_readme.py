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
            "slowest mesh of more than 5 000 triangles a surface took 2.7 s (parallel plates)"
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


def test_readme_writes_the_table_and_keeps_what_its_run_printed(tmp_path, monkeypatch):
    """The prose may quote a run's printed figures from docs/bench/NAME.txt
    (prosim.lesson_figures); the table goes between its markers, the rest stays."""
    readme = tmp_path / "README.md"
    readme.write_text("Intro.\n<!-- table: prosim bench fake -->\nold\n<!-- end table -->\n"
                      "After.\n")

    def fake_run():
        print("fake: 2258 patches in 1.5 s")
        return [{"patches": 2258}]

    monkeypatch.setitem(bench.README_TABLES, "fake", [
        ("fake", fake_run, lambda records, seconds: f"| {records[0]['patches']} |\n")])
    monkeypatch.delenv("PROSIM_QUICK", raising=False)
    bench._into_readme("fake", quick=False, readme=readme)
    assert readme.read_text() == ("Intro.\n<!-- table: prosim bench fake -->\n| 2258 |\n"
                                  "<!-- end table -->\nAfter.\n")
    kept = (tmp_path / "docs" / "bench" / "fake.txt").read_text().splitlines()
    assert kept[0].startswith("# prosim bench fake --readme, ")
    assert kept[1:] == ["fake: 2258 patches in 1.5 s"]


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


def test_the_hierarchical_scaling_and_accuracy_tables_are_the_ones_their_functions_make():
    from prosim.bench.hierarchical import accuracy_table, scaling_table

    def size(eps, leaves, links, clusters, seconds, mib):
        return {"section": "scaling", "scene": "room", "mesh": f"eps={eps:g}",
                "parameter": eps, "leaves": leaves, "links": links, "cluster links": clusters,
                "seconds": seconds, "memory peak MiB": mib,
                "dense matrix GiB": 8 * leaves ** 2 / 2 ** 30}

    runs = [size(1e-2, 2255, 138243, 56250, 9.9, 632.2), size(1e-5, 31727, 597739, 100, 75.4,
                                                              2779),
            size(3e-6, 58282, 1468306, 200, 166.2, 5122),
            size(1e-6, 101558, 3527184, 259235, 265.2, 6510)]
    made = scaling_table(runs + [{"section": "scaling", "scene": "room", "mesh": "fit",
                                  "runs": 4, "links exponent": 0.83,
                                  "seconds exponent": 0.87}], 600)
    assert "| 1e-2 | 2 255 | 138 243 | 56 250 | 9.9 | 632 | 0.0379 |" in made
    assert "| 1e-6 | 101 558 | 3 527 184 | 259 235 | 265.2 | 6 510 | 76.8 |" in made
    said = " ".join(made.split())
    assert "links grow as leaves^0.83 and seconds as leaves^0.87" in said
    assert "Between the last 3 runs links grow as leaves^1.5 to 1.6" in said
    assert "The largest run, 101 558 leaves, took 4 min 25 s and 6.4 GiB" in said

    def run(mesh, parameter, leaves, links, seconds, flat, gouraud):
        return {"section": "accuracy", "scene": "two_boxes", "mesh": mesh,
                "parameter": parameter, "leaves": leaves, "links": links, "seconds": seconds,
                "flat rms": flat, "gouraud rms": gouraud}

    records = [{"section": "accuracy", "scene": "two_boxes", "mesh": "reference",
                "leaves": 2872, "seconds": 13.6, "memory peak MiB": 549.0, "full": True},
               run("uniform h=0.5", 0.5, 189, None, 0.08, 0.187, 0.216),
               run("full h=0.5", 0.5, 189, None, 0.31, 0.101, 0.127),
               run("full h=0.25", 0.25, 720, None, 1.79, 0.045, 0.051),
               run("adaptive rms t=0.0014", 1.4e-3, 397, None, 0.27, 0.080, 0.083),
               run("hierarchical eps=0.0001", 1e-4, 525, 43398, 1.74, 0.054, 0.057),
               run("hier. leaves eps=0.0001", 1e-4, 525, 49461, 1.38, None, None),
               {"section": "summary", "scene": "two_boxes", "mesh": None}]
    made = accuracy_table(records, 60)
    for row in ("| uniform h=0.5, substructured | 189 | - | 0.08 | 0.187 | 0.216 |",
                "| full h=0.25 | 720 | - | 1.79 | 0.045 | 0.051 |",
                "| adaptive `rms` t=1.4e-3 | 397 | - | 0.27 | 0.080 | 0.083 |",
                "| hierarchical eps=1e-4 | 525 | 43 398 | 1.74 | 0.054 | 0.057 |",
                '| hierarchical `receive="leaves"` eps=1e-4 | 525 | 49 461 | 1.38 | n/a | n/a |'):
        assert row in made
    said = " ".join(made.split())
    assert "the full solve (`direct` on `nishita`) on 2 872 elements, 13.6 s, 549 MiB" in said
    assert "from the full meshes' observed order (1.17), is about 0.036" in said
    for marker in ("hierarchical_scaling", "hierarchical_accuracy",
                   "hierarchical_accuracy_fine"):
        assert "| mesh |" in tables()[marker] or "| eps |" in tables()[marker]


def test_the_fronts_table_is_the_one_its_function_makes():
    from prosim.bench.fronts import fronts_table
    from prosim.compare import Trial

    def trial(name, knobs, seconds, rms, pictured, default=False, front=True):
        return Trial("form factors", name, knobs, seconds, rms, rms, pictured, default,
                     front=front)

    room = [trial("hemicube", {"resolution": 16}, 0.77, 0.17, 0.071),
            trial("hemicube", {"resolution": 64}, 18.1, 0.163, 0.025, default=True,
                  front=False),
            trial("hemicube", {"resolution": 64, "sample_order": 2}, 20.0, 0.04, 0.02,
                  front=False),
            trial("nishita", {"order": 3}, 29.56, 1.2e-3, 5.0e-4, default=True)]
    cube = [trial("nishita", {"order": 2}, 2.25, 2.6e-4, 2.6e-4),
            trial("hemicube", {"resolution": 16}, 0.29, 0.11, 0.073, front=False),
            trial("hierarchical", {"eps": 0.01}, 2.8, 4.1e-2, 4e-2, front=False)]
    results = {"room": {"trials": room, "patches": 2725, "reference": {"own_rms_error": 4e-4}},
               "cube_in_cube": {"trials": cube, "patches": 1232,
                                "reference": {"own_rms_error": 2e-4}}}
    made = fronts_table(results, 900)
    assert ("| hemicube resolution=16 | 0.77 | 1.7e-01 | 7.1e-02 | nishita order=2 | 2.25 | "
            "2.6e-04 | 2.6e-04 |") in made
    assert "| ★ nishita order=3 | 29.56 | 1.2e-03 | 5.0e-04 |  |  |  |  |" in made
    said = " ".join(made.split())
    assert ("`room`: the hemicube's RMS error 16.3 to 17.0 % over its resolutions, 4.0 % with "
            "sample_order=2; the reference's own 4e-4") in said
    assert ("`cube_in_cube`, hierarchical (patches not split) at eps 0.01: RMS 4.1e-2 in "
            "2.8 s, none on the front") in said
    header = [line for line in made.splitlines() if line.startswith("| `room`")]
    assert header and header[0] in tables()["compare"]


def test_the_scaling_table_is_the_one_its_function_makes():
    from prosim.bench.scaling import readme_table

    mib = 2 ** 20
    stored = [{"patches": 750, "hemicube s": 1.49, "hemicube bytes": 76 * mib,
               "analytic s": 0.86, "analytic bytes": 111 * mib, "jacobi s": 0.03,
               "jacobi bytes": 5 * mib, "jacobi steps": 39, "direct s": 0.02,
               "direct bytes": 4 * mib},
              {"patches": 20280, "hemicube s": 37.8, "hemicube bytes": 3194 * mib,
               "jacobi s": 10.3, "jacobi bytes": 3142 * mib, "jacobi steps": 39}]
    exponents = {"hemicube time": 0.96, "hemicube memory": 1.15, "analytic time": 1.66,
                 "analytic memory": 0.69, "jacobi time": 1.72, "jacobi memory": 1.99,
                 "direct time": 2.15, "direct memory": 2.12}
    free = [{"patches": 20280, "progressive s": 9.2, "progressive bytes": 70 * mib,
             "shots": 4000, "matrix would take": 8 * 20280 ** 2}]
    made = readme_table({"stored": stored, "matrix free": free, "exponents": exponents,
                         "stored matrix fits up to": 34_870}, 400)
    assert "| 750 | 1.49 | 76 | 0.86 | 111 | 0.03 | 5 | 0.02 | 4 |" in made
    assert "| 20 280 | 37.8 | 3 194 |  |  | 10.3 | 3 142 |  |  |" in made
    assert ("| **fitted exponent** (time, memory) | **0.96**, 1.15 | | **1.66**, 0.69 | | "
            "**1.72**, 1.99 | | **2.15**, 2.12 | |") in made
    said = " ".join(made.split())
    assert "Jacobi takes 39 steps at every size" in said and "fit up to about 35 000" in said
    assert ("shoots 4 000 hemicube rows in 9.2 s at 20 280 patches (2.3 ms a shot, 70 MiB; "
            "the matrix would take 3.1 GiB).") in said
    header = [line for line in made.splitlines() if line.startswith("| patches")]
    assert header and header[0] in tables()["scaling"]


def test_a_caption_is_wrapped_but_never_inside_a_number():
    from prosim.bench.readme import caption

    text = "word " * 17 + "at 41 070 patches and 1 000 000 leaves, " + "more " * 20
    wrapped = caption(text)
    assert all(len(line) <= 92 for line in wrapped.splitlines())
    assert "41 070" in wrapped and "1 000 000" in wrapped
    assert " ".join(wrapped.split()) == " ".join(text.split())
