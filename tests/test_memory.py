"""Memory: a warning before an allocation that may not fit, an error before one that cannot."""
import collections
import warnings

import numpy as np
import psutil
import pytest

import prosim
from prosim.errors import MemoryShortError, ProsimError
from prosim.materials import Material
from prosim.records import Patches
from prosim.testing import unit_cube

Memory = collections.namedtuple("Memory", "total available")
Swap = collections.namedtuple("Swap", "total")


def machine(monkeypatch, total, available, swap=0):
    monkeypatch.setattr(psutil, "virtual_memory", lambda: Memory(total, available))
    monkeypatch.setattr(psutil, "swap_memory", lambda: Swap(swap))


def lit_cube():
    cube = unit_cube(4)
    return Patches.from_corners(cube.vertices, cube.corners, np.zeros(cube.n, int),
                                [Material("lit", reflectance=(0.5,) * 3, emission=(1,) * 3)])


def test_a_matrix_larger_than_memory_and_swap_is_refused_before_it_is_allocated(monkeypatch):
    patches = lit_cube()                       # 96 patches: F takes 73 728 bytes
    machine(monkeypatch, total=50_000, available=40_000, swap=10_000)
    with pytest.raises(MemoryShortError, match=r"96 x 96 form-factor matrix.*progressive.*coarser"):
        prosim.form_factors(patches, "hemicube", resolution=8)
    assert issubclass(MemoryShortError, ProsimError) and issubclass(MemoryShortError, MemoryError)


def test_a_matrix_that_may_not_fit_is_warned_of_and_computed(monkeypatch):
    patches = lit_cube()
    machine(monkeypatch, total=10 ** 9, available=80_000)       # 73 728 > 0.8 x 80 000
    with pytest.warns(ResourceWarning, match="may not fit"):
        F = prosim.form_factors(patches, "hemicube", resolution=8)
    assert F.row_sums() == pytest.approx(np.ones(96))
    machine(monkeypatch, total=10 ** 9, available=10 ** 8)
    with warnings.catch_warnings():
        warnings.simplefilter("error")            # plenty of room: no warning
        prosim.form_factors(patches, "hemicube", resolution=8)


def test_solvers_check_their_copies_of_the_matrix(monkeypatch):
    patches = lit_cube()
    F = prosim.form_factors(patches, "hemicube", resolution=8)
    machine(monkeypatch, total=100_000, available=90_000)      # warn above 72 000
    # direct's two copies (147 456 bytes) cannot fit; progressive from the rows needs none
    with pytest.raises(MemoryShortError, match="'direct' \\(2 copies.*device=False"):
        prosim.solve(patches, F, "direct")
    with pytest.warns(ResourceWarning, match="'jacobi' \\(1 copy"):
        prosim.solve(patches, F, "jacobi")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        prosim.solve(patches, F, "progressive", device=False, tol=1e-3, max_steps=10 ** 5)


def test_the_form_factor_record_holds_the_methods_matrix_without_a_second_copy():
    """(The pairwise methods' batches add a working set of their own, of fixed size.)"""
    import tracemalloc

    patches = unit_cube(12)                           # 864 patches: the matrix is 6 MB
    matrix = 8 * patches.n ** 2
    tracemalloc.start()
    F = prosim.form_factors(patches, "hemicube", resolution=8)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 1.6 * matrix, peak / matrix         # two copies would be 2
    assert not F.matrix.flags.writeable
    # an array the caller gave stays theirs: the record copies it
    mine = np.array(F.matrix)
    assert prosim.FormFactors(mine, patches.areas, "mine").matrix is not mine and mine.flags.writeable
