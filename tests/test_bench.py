"""The benches' shared parts: strict JSON, fitted exponents, the scaling case, the peers' hint."""
import builtins
import json

import numpy as np
import pytest

from prosim.bench import machine
from prosim.report import to_json
from prosim.bench.scaling import cube_case, fitted_exponent
from prosim.errors import ProsimError


def test_bench_json_is_strict_and_keeps_numpy_values():
    text = to_json({"a": np.float64(0.5), "b": [np.int64(3), float("nan")], "c": np.arange(2),
                    "d": {"e": float("inf"), 1: True}})
    assert json.loads(text) == {"a": 0.5, "b": [3, None], "c": [0, 1], "d": {"e": None, "1": True}}


def test_machine_details_name_the_cores_memory_and_versions():
    details = machine()
    assert details["cores"] >= 1 and details["memory GiB"] > 0
    assert {"numpy", "jax", "prosim"} <= set(details["versions"])


def test_fitted_exponents_recover_a_power_law_above_the_fixed_costs():
    n = np.array([100, 300, 1000, 3000, 10000])
    assert fitted_exponent(n, 5e-6 * n ** 2.0 + np.where(n < 700, 3.0, 0)) == pytest.approx(2.0)
    assert np.isnan(fitted_exponent([100, 200], [1, 2]))


def test_the_scaling_case_is_the_lit_cube_around_a_cube():
    patches = cube_case(4)
    assert patches.n == 6 * 16 + 6 * 4 and patches.emission.min() == 1


def test_the_peers_bench_names_the_extra_to_install(monkeypatch):
    from prosim.bench.peers import bench_peers

    real = builtins.__import__

    def without(name, *args, **kwargs):
        if name == "pyviewfactor":
            raise ImportError("no pyviewfactor")
        return real(name, *args, **kwargs)
    monkeypatch.setattr(builtins, "__import__", without)
    with pytest.raises(ProsimError, match=r'pip install -e "\.\[peers\]"'):
        bench_peers(quick=True)


def test_the_adaptive_bench_runs_a_small_case_and_its_errors_fall(tmp_path, capsys):
    from prosim.bench.adaptive import bench_adaptive

    records = bench_adaptive(out=tmp_path, cases={"cube_in_cube": (0.7, 0.175)},
                             thresholds={"max": (0.2,), "rms": (3e-3,),
                                         "rms four-way": (3e-3,)})
    by_mesh = {r["mesh"]: r for r in records if r["mesh"] not in ("equal error", "reference")}
    assert set(by_mesh) == {"uniform h=0.35", "uniform h=0.7", "patches", "max t=0.2",
                            "rms t=0.003", "rms four-way t=0.003"}
    # the README's table of them (prosim bench adaptive --readme): read at h = 4 x 0.175
    from prosim.bench.adaptive import readme_table
    table = readme_table(records, 30.0)
    rows = [line for line in table.splitlines() if line.startswith("| `cube_in_cube`, 0.7 |")]
    assert len(rows) == 3 and all(line.count("|") == 7 for line in rows)
    reference = next(r for r in records if r["mesh"] == "reference")
    assert (f"a reference of {reference['elements']:,} elements of edge 0.175".replace(",", " ")
            in " ".join(table.split()))
    for mesh in ("uniform h=0.35", "max t=0.2", "rms t=0.003", "rms four-way t=0.003"):
        assert by_mesh[mesh]["elements"] > by_mesh["patches"]["elements"]
        assert by_mesh[mesh]["flat rms"] < by_mesh["patches"]["flat rms"]
    printed = capsys.readouterr().out
    assert "equal error" in printed and "observed order" in printed
    assert f"edge <= 0.175, {reference['elements']} elements" in printed
    assert len(list(tmp_path.glob("cube_in_cube_*_mesh.png"))) == 4
    with pytest.raises(ProsimError, match="no series.*'rms four-way'"):
        bench_adaptive(out=tmp_path, thresholds={"rms 4": (3e-3,)})
    # its pictures are not overwritten without force, and that is found before any work
    before = {p: p.read_bytes() for p in tmp_path.glob("*.png")}
    with pytest.raises(ProsimError, match=r"cube_in_cube_max_uniform_mesh.png exists \(an "
                       r"earlier bench's picture\); give another --out, or --force"):
        bench_adaptive(out=tmp_path, cases={"cube_in_cube": (0.7, 0.175)},
                       thresholds={"max": (0.2,)})
    assert "prosim bench adaptive" not in capsys.readouterr().out
    assert {p: p.read_bytes() for p in tmp_path.glob("*.png")} == before
