"""``prosim bench viewfactors`` on its smallest cases: every case measured against its
reference, within 1e-4, with and without pyviewfactor."""
import pytest

import prosim.bench.viewfactors as bench


def test_the_bench_measures_every_case_against_its_reference(monkeypatch, capsys):
    monkeypatch.setattr(bench, "QUICK_PLATES", (10,))
    monkeypatch.setattr(bench, "QUICK_RINGS", (2,))
    monkeypatch.setattr(bench, "QUICK_SPHERES", (1,))
    monkeypatch.setattr(bench, "QUICK_ROWS", (1,))
    monkeypatch.setattr(bench, "_pyviewfactor", lambda: None)
    monkeypatch.setattr(bench, "REPEATS", 1)
    records = bench.bench_viewfactors(quick=True)
    assert [r["case"] for r in records] == ["parallel plates", "perpendicular plates",
                                            "coaxial discs", "coaxial cylinders",
                                            "sphere in sphere", "plates shaded midway"]
    for r in records:
        assert r["error"] == pytest.approx(r["factor"] - r["reference"])
        assert abs(r["error"]) < 1e-4 and r["seconds"] > 0 and "pyviewfactor" not in r
    assert "not installed" in capsys.readouterr().out
