"""The hierarchical bench on a tiny case: every run recorded and measured, its picture kept."""
import math

import pytest

from prosim.errors import ProsimError


def test_the_hierarchical_bench_measures_every_run_and_keeps_its_picture(tmp_path, capsys):
    from prosim.bench.hierarchical import bench_hierarchical

    case = {"cube_in_cube": (0.7, 0.175)}
    records = bench_hierarchical(quick=True, out=tmp_path, cases=case, eps_values=(1e-2, 1e-3),
                                 thresholds=(3e-3,), scaling_eps=(1e-2, 1e-3),
                                 scaling_case=("cube_in_cube", 0.7), leaves_eps=(1e-3,),
                                 shadow_cases={"cube_in_cube": (0.7, 1e-3)})
    accuracy = {r["mesh"]: r for r in records if r["section"] == "accuracy"}
    assert accuracy["reference"]["full"]        # few elements: the full system, solved
    assert set(accuracy) == {"reference", "uniform h=0.7", "uniform h=0.35",
                             "full h=0.7", "full h=0.35",
                             "adaptive rms t=0.003", "hierarchical eps=0.01",
                             "hierarchical eps=0.001", "hier. leaves eps=0.001"}
    for mesh, record in accuracy.items():
        if mesh != "reference":
            assert "error unavailable" not in record, record
            for name in ("flat rms", "flat max", "gouraud rms"):
                assert math.isfinite(record[name]) and record[name] >= 0, (mesh, name)
            assert record["flat max"] >= record["flat rms"]
            assert record["leaves"] <= accuracy["reference"]["leaves"]
    coarse, fine = accuracy["hierarchical eps=0.01"], accuracy["hierarchical eps=0.001"]
    assert fine["leaves"] >= coarse["leaves"] and fine["links"] >= coarse["links"]
    assert coarse["links"] >= coarse["cluster links"] >= 0
    # links moved down to the leaves: at least as many as where they were received
    assert accuracy["hier. leaves eps=0.001"]["links"] >= fine["links"]
    scaling = [r for r in records if r["section"] == "scaling" and r["mesh"] != "fit"]
    assert [r["parameter"] for r in scaling] == [1e-2, 1e-3]
    assert scaling[1]["leaves"] >= scaling[0]["leaves"]
    for r in scaling:
        assert r["dense matrix GiB"] == pytest.approx(8 * r["leaves"] ** 2 / 2 ** 30)
        assert r["memory peak MiB"] > 0          # each size measured in a process of its own
    assert [r["scene"] for r in records if r["section"] == "summary"] == ["cube_in_cube"]
    shadows = [r for r in records if r["section"] == "shadows"]
    assert [r["scene"] for r in shadows] == ["cube_in_cube"]
    counts = [shadows[0][f"{name} leaves"] for name in ("lit", "penumbra", "umbra")]
    assert 0 < sum(counts) <= shadows[0]["leaves"] and counts[0] > 0
    assert (tmp_path / "cube_in_cube_hierarchical_shadows.png").stat().st_size > 0
    printed = capsys.readouterr().out
    assert "reference" in printed and "cost against size" in printed
    # the README's tables of them (prosim bench hierarchical --readme)
    from prosim.bench.hierarchical import accuracy_table, scaling_table, shadows_table
    assert accuracy_table(records, 9.0).count("| hierarchical eps=") == 2
    assert scaling_table(records, 9.0).count("\n| 1e-") == 2
    assert "| `cube_in_cube` (h=0.7) | 1e-3 |" in shadows_table(records, 9.0)
    picture = tmp_path / "cube_in_cube_hierarchical_mesh.png"
    assert picture.stat().st_size > 0
    # without force the picture is not overwritten, and that is found before any work
    before = picture.read_bytes()
    with pytest.raises(ProsimError, match=r"cube_in_cube_hierarchical_mesh.png exists \(an "
                       r"earlier bench's picture\); give another --out, or --force"):
        bench_hierarchical(quick=True, out=tmp_path, cases=case)
    assert "prosim bench hierarchical" not in capsys.readouterr().out
    assert picture.read_bytes() == before
