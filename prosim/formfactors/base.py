"""The contract every form-factor method follows.

A method is a small frozen dataclass: its fields are its parameters (knobs), its class
attributes its registry ``name`` and capabilities. It computes the whole matrix
(:meth:`FormFactorMethod.matrix`) and one row at a time (:meth:`FormFactorMethod.row`,
what progressive refinement shoots with, no matrix stored). Methods never change their
inputs; randomness comes only from a ``seed`` field.
"""
from __future__ import annotations

import dataclasses
import os
import threading
import time
import weakref
from typing import ClassVar

import numpy as np

from ..errors import ProsimError
from ..memory import check_room
from ..records import FormFactors, Patches


class FormFactorError(ProsimError):
    """A form-factor method was asked for something it cannot do."""


_CACHE: dict[tuple[int, str], tuple] = {}
_CACHE_LOCK = threading.RLock()   # builds may ask for other cached data


def cached_on(patches: Patches, key: str, build):
    """``build(patches)``, kept while ``patches`` lives (patches are immutable): per-patch data
    that many pairs or rows share, such as a BVH or Gauss rules."""
    slot = (id(patches), key)
    with _CACHE_LOCK:
        hit = _CACHE.get(slot)
        if hit is not None and hit[0]() is patches:
            return hit[1]
        value = build(patches)
        _CACHE[slot] = (weakref.ref(patches, lambda _: _CACHE.pop(slot, None)), value)
        return value


def quick() -> bool:
    """True under PROSIM_QUICK=1: methods' defaults drop to low resolutions and sample counts."""
    return os.environ.get("PROSIM_QUICK") == "1"


@dataclasses.dataclass(frozen=True)
class FormFactorMethod:
    """Base class: subclasses set the class attributes and implement ``_rows``."""

    name: ClassVar[str] = ""
    handles_occlusion: ClassVar[bool] = False
    exact_unoccluded: ClassVar[bool] = False
    needs_planar: ClassVar[bool] = True
    # ``_rows(patches, rows, columns=...)`` sums patches into columns as it goes (what a
    # patch's elements need: the summed rows, without the (rows, elements) ones first)
    sums_into_columns: ClassVar[bool] = False

    def matrix(self, patches: Patches, progress: bool = False, back="auto") -> FormFactors:
        """All form factors F_ij, (n, n).

        ``back``: also the transmission factors T_ij from the back of every patch that
        transmits light ("auto": when some patch does; True: every patch; False: none).
        """
        self._check(patches)
        transmitting = back is True or (back == "auto" and patches.transmittance.max() > 0)
        check_room(8 * patches.n ** 2 * (2 if transmitting else 1),
                   f"the {patches.n} x {patches.n} form-factor matrix"
                   + (" and its back factors" if transmitting else ""),
                   "Solve without storing it (prosim.solve(patches, None, 'progressive', "
                   f"method={self.name!r}): rows on demand), or mesh coarser (a larger "
                   "max_edge / --patch-size).")
        start = time.perf_counter()
        matrix, counts = self._matrix(patches, progress)
        behind = None
        if back not in (True, False, "auto"):
            raise FormFactorError(f"back is {back!r}; give True, False or 'auto'")
        rows = np.arange(patches.n) if back is True else \
            np.flatnonzero(patches.transmittance.max(axis=1) > 0) if back == "auto" else \
            np.zeros(0, int)
        if len(rows):
            behind = np.zeros_like(matrix)
            # a sheet's side sends on what arrives at its other side: T_ij = F_twin(i) j
            sides = rows[patches.twin[rows] >= 0]
            behind[sides] = matrix[patches.twin[sides]]
            rows = rows[patches.twin[rows] < 0]
        for block in np.array_split(rows, max(1, len(rows) // 64)) if len(rows) else ():
            behind[block], c = self._back_rows(patches, block)
            for key, value in c.items():
                counts[f"back {key}"] = counts.get(f"back {key}", 0) + value
        seconds = time.perf_counter() - start
        nbytes = int(matrix.nbytes) + (0 if behind is None else int(behind.nbytes))
        for owned in (matrix, behind):    # the record takes them as they are, without a copy
            if owned is not None:
                owned.setflags(write=False)
        cost = {"seconds": seconds, "bytes": nbytes, **counts}
        return FormFactors(matrix, patches.areas, self.name, self.parameters(), cost,
                           back=behind)

    def back_row(self, patches: Patches, i: int) -> np.ndarray:
        """(n,) float: T_ij, from the back of patch ``i`` (transmission); for a sheet's side,
        F of its other side."""
        self._check(patches)
        if not 0 <= int(i) < patches.n:
            raise FormFactorError(f"patch index {i} is out of range: there are {patches.n} patches")
        if patches.twin[i] >= 0:
            return self.row(patches, patches.twin[i])
        return self._back_rows(patches, np.array([int(i)]))[0][0]

    def row(self, patches: Patches, i: int) -> np.ndarray:
        """(n,) float: F_ij for every j, from patch ``i``."""
        self._check(patches)
        if not 0 <= int(i) < patches.n:
            raise FormFactorError(f"patch index {i} is out of range: there are {patches.n} patches")
        return self._rows(patches, np.array([int(i)]))[0][0]

    def parameters(self) -> dict:
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    # to implement ---------------------------------------------------------------------
    def _rows(self, patches: Patches, rows: np.ndarray) -> tuple[np.ndarray, dict]:
        """((len(rows), n) float form factors from the given patches, cost counts)."""
        raise NotImplementedError

    def _back_rows(self, patches: Patches, rows: np.ndarray) -> tuple[np.ndarray, dict]:
        """((len(rows), n) float transmission factors from the backs of the patches, counts)."""
        raise NotImplementedError

    def _matrix(self, patches: Patches, progress: bool) -> tuple[np.ndarray, dict]:
        """Default: row blocks, with a progress bar when asked."""
        from tqdm import tqdm

        n = patches.n
        out = np.zeros((n, n))
        totals: dict = {}
        blocks = np.array_split(np.arange(n), max(1, n // 64))
        for block in tqdm(blocks, desc=f"form factors ({self.name})", disable=not progress,
                          unit="block"):
            out[block], counts = self._rows(patches, block)
            for key, value in counts.items():
                totals[key] = totals.get(key, 0) + value
        return out, totals

    def _check(self, patches: Patches) -> None:
        if not isinstance(patches, Patches):
            raise FormFactorError(f"form factors need prosim Patches, got {type(patches).__name__}; "
                                  "make them with prosim.make_patches(scene)")


def worker_count() -> int:
    """Threads for pairwise work: the cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


@dataclasses.dataclass(frozen=True)
class PairwiseMethod(FormFactorMethod):
    """A method that computes the exchange A_i F_ij (= A_j F_ji) pair by pair.

    Subclasses implement ``_exchange(patches, i, j, back=False) -> (values, counts)`` for
    pairs i < j (``back``: from the back of each i, any order). ``values`` is (b,) A_i F_ij =
    A_j F_ji: the matrix is built from the upper triangle, so it is exactly reciprocal; or
    (2, b): A_i F_ij and A_j F_ji computed apart (a method that integrates over each row's own
    patch). A row asks for the same ordered pairs, so it equals the matrix's row exactly.
    """

    # pairs handed to one _exchange call: larger batches share more per-batch work, smaller
    # ones keep memory down
    pairs_per_batch: ClassVar[int] = 20_000

    def _exchange(self, patches, i, j, back=False):
        raise NotImplementedError

    def _matrix(self, patches, progress):
        from concurrent.futures import ThreadPoolExecutor, as_completed

        from tqdm import tqdm

        n = patches.n
        i, j = np.triu_indices(n, k=1)
        exchange = np.zeros((n, n))
        totals: dict = {}
        size = self.pairs_per_batch
        starts = range(0, len(i), size)

        def batch(start):
            bi, bj = i[start:start + size], j[start:start + size]
            values, counts = self._exchange(patches, bi, bj)
            if values.ndim == 2:
                exchange[bi, bj], exchange[bj, bi] = values
            else:
                exchange[bi, bj] = exchange[bj, bi] = values
            return counts

        # numpy lets go of the GIL inside its loops, so batches on threads use every core
        with ThreadPoolExecutor(worker_count()) as pool, \
                tqdm(total=len(starts), desc=f"form factors ({self.name})", disable=not progress,
                     unit="batch") as bar:
            for done in as_completed([pool.submit(batch, start) for start in starts]):
                _add(totals, done.result())
                bar.update()
        exchange /= patches.areas[:, None]     # in place: one n x n, not two
        return exchange, totals

    def _rows(self, patches, rows):
        return self._pair_rows(patches, rows, back=False)

    def _back_rows(self, patches, rows):
        return self._pair_rows(patches, rows, back=True)

    def _pair_rows(self, patches, rows, back):
        n = patches.n
        out = np.zeros((len(rows), n))
        totals: dict = {}
        for k, i in enumerate(rows):
            j = np.delete(np.arange(n), i)
            if back:
                values, counts = self._exchange(patches, np.full(len(j), i), j, back=True)
            else:
                values, counts = self._exchange(patches, np.minimum(i, j), np.maximum(i, j))
                if values.ndim == 2:  # row i's own values: the first where i is the lower index
                    values = np.where(i < j, values[0], values[1])
            out[k, j] = values / patches.areas[i]
            _add(totals, counts)
        return out, totals


def _add(totals: dict, counts: dict) -> None:
    for key, value in counts.items():
        totals[key] = totals.get(key, 0) + value
