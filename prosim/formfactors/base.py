"""The contract every form-factor method follows.

A method is a small frozen dataclass: its fields are its parameters (knobs), its class
attributes its registry ``name`` and capabilities. It computes the whole matrix
(:meth:`FormFactorMethod.matrix`) and one row at a time (:meth:`FormFactorMethod.row`,
what progressive refinement shoots with, no matrix stored). Methods never change their
inputs; randomness comes only from a ``seed`` field.
"""
from __future__ import annotations

import dataclasses
import hashlib
import os
import threading
import time
import weakref
from typing import ClassVar

import numpy as np
from scipy.sparse import csr_matrix

from ..bounds import Knob, check_knobs
from ..errors import FormFactorError
from ..memory import check_room
from ..records import FormFactors, Patches


# work a method is refused beyond, at the rates it declares (``work_rates``, measured on the
# 2-core machine the benches run on, scaled by the cores here): longer than this cannot be
# meant, and would be killed or given up midway
MAX_WORK_SECONDS = 2 * 86400
SMALL_BATCH = 1 << 26      # bytes: a batch this small fits wherever PROSIM runs (not checked)

_CACHE: dict[tuple[int, str], tuple] = {}
_CACHE_LOCK = threading.RLock()   # builds may ask for other cached data


def cached_on(patches: Patches, key: str, build):
    """``build(patches)``, kept while ``patches`` lives (patches are immutable): per-patch data
    that many pairs or rows share, such as a BVH or Gauss rules. Any immutable record will
    do (the solvers keep on FormFactors that their values were checked)."""
    slot = (id(patches), key)
    with _CACHE_LOCK:
        hit = _CACHE.get(slot)
        if hit is not None and hit[0]() is patches:
            return hit[1]
        value = build(patches)
        _CACHE[slot] = (weakref.ref(patches, lambda _: _CACHE.pop(slot, None)), value)
        return value


@dataclasses.dataclass(frozen=True)
class Declared:
    """The accuracy a method declares, which the contract tests hold it to.

    Attributes
    ----------
    accurate_knobs : dict
        Knobs at which it is accurate on the unit cube of 2 x 2 patches a face (and its
        transmission factors are tested).
    accurate_error : float
        The largest absolute entry error there, against ``analytic``.
    row_sum_error : float
        How far a row may sum from 1 in a closed convex room, at its defaults.
    back_error : float
        Relative error of its transmission factors (``back_row``) at ``accurate_knobs``,
        against ``analytic``'s through a thin wall that nothing else blocks.
    sampled_knobs : dict or None
        Knobs that give it several sample points a patch (None: it has no such knob): its
        cure for patches as close to each other as they are large.
    """
    accurate_knobs: dict
    accurate_error: float
    row_sum_error: float
    back_error: float
    sampled_knobs: dict | None = None


@dataclasses.dataclass(frozen=True)
class FormFactorMethod:
    """Base class: subclasses set the class attributes and implement ``_rows``.

    Everything others need to know about a method is on its class, so that adding one is
    its file and its registry line.

    Attributes
    ----------
    name : str
        Registry key, the name of its file.
    handles_occlusion : bool
        Whether what stands between two patches is taken into account.
    needs_planar : bool
        Whether patches must be planar.
    compare_settings, compare_quick_settings : tuple of dict
        Knob settings ``prosim compare`` sweeps (the quick ones under ``quick``): the
        defaults among them (marked), cheaper and dearer ones. Default: the defaults alone.
    bench_settings : tuple of dict
        Knob settings ``prosim bench formfactors`` measures. Default: the defaults alone.
    cost_family : str
        Whose measured exponent of time against patches its time follows in
        :mod:`prosim.trade` (a key of the calibration's ``exponents``): "hemicube" for
        methods that cast from each patch, "analytic" for those that integrate every pair.
        "" (the default): none yet; the trade refuses its calibrated settings, saying so.
    tuning_ranges : dict
        knob -> (lo, hi): the integer knobs :func:`prosim.design.knobs.tune` may set, and
        their bounds. Default: none.
    declared : Declared or None
        The accuracy it declares (see :class:`Declared`); None: none yet, which the
        contract tests refuse.
    knobs : dict
        knob -> :class:`~prosim.bounds.Knob`: what each knob may be, checked when the
        method is made (every knob declares one).
    work_rates : dict
        unit -> how many of them (rays, pairs) a second it does on the benches' 2-core
        machine (``prosim bench formfactors``): with :meth:`work`, what refuses a setting
        that would take more than MAX_WORK_SECONDS before it starts.

    ``exact_unoccluded`` and :meth:`declared_error` belong to an instance (they depend on
    the knobs).
    """

    name: ClassVar[str] = ""
    handles_occlusion: ClassVar[bool] = False
    needs_planar: ClassVar[bool] = True
    compare_settings: ClassVar[tuple[dict, ...]] = ({},)
    compare_quick_settings: ClassVar[tuple[dict, ...]] = ({},)
    bench_settings: ClassVar[tuple[dict, ...]] = ({},)
    cost_family: ClassVar[str] = ""
    tuning_ranges: ClassVar[dict[str, tuple[int, int]]] = {}
    declared: ClassVar[Declared | None] = None
    knobs: ClassVar[dict[str, Knob]] = {}
    work_rates: ClassVar[dict[str, float]] = {}
    # ``_rows`` and ``_back_rows`` take ``columns=`` and sum patches into them as they go
    # (what elements need of whole patches: the summed rows, without the (rows, elements)
    # ones first); the others' rows are summed after (:meth:`rows`)
    sums_into_columns: ClassVar[bool] = False

    def __post_init__(self):
        check_knobs(self.name, self.parameters(), self.knobs, FormFactorError)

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
        self.check_work(patches, patches.n * (2 if transmitting else 1))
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

    def rows(self, patches: Patches, rows, columns=None, back: bool = False) -> np.ndarray:
        """The form factors from some patches, each row summed into groups of patches if
        asked: what elements need of whole patches (:mod:`prosim.formfactors.elements`).

        Parameters
        ----------
        patches : Patches
        rows : (b,) int
            The patches the factors are from.
        columns : (n,) int, optional
            The column each patch adds to, k = ``columns.max() + 1`` of them (say the patch
            each element belongs to, for elements as ``patches``). Default: each patch its
            own, k = n.
        back : bool
            From the backs of the patches (transmission, T); a sheet's side takes the F of
            its other side.

        Returns
        -------
        (b, k) float
        """
        self._check(patches)
        rows = self._indices(patches, rows)
        self.check_work(patches, len(rows))
        if columns is not None:
            columns = np.asarray(columns)
            if columns.shape != (patches.n,) or columns.dtype.kind not in "iu" or \
                    (len(columns) and columns.min() < 0):
                raise FormFactorError(f"columns must be one integer >= 0 per patch, "
                                      f"({patches.n},); got {columns.dtype} {columns.shape}")
        if not back:
            return self._grouped_rows(patches, rows, columns, back=False)
        twin = patches.twin[rows]
        sides = twin >= 0
        width = patches.n if columns is None else int(columns.max()) + 1
        out = np.zeros((len(rows), width))
        if sides.any():
            out[sides] = self._grouped_rows(patches, twin[sides], columns, back=False)
        if (~sides).any():
            out[~sides] = self._grouped_rows(patches, rows[~sides], columns, back=True)
        return out

    def back_row(self, patches: Patches, i: int) -> np.ndarray:
        """(n,) float: T_ij, from the back of patch ``i`` (transmission); for a sheet's side,
        F of its other side."""
        return self.rows(patches, [i], back=True)[0]

    def row(self, patches: Patches, i: int) -> np.ndarray:
        """(n,) float: F_ij for every j, from patch ``i``."""
        return self.rows(patches, [i])[0]

    def parameters(self) -> dict:
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    def work(self, patches: Patches, rows: int) -> dict:
        """Before any is done: about how much work ``rows`` rows of ``patches`` take, as
        unit -> count (the units of ``work_rates``), and "bytes": the memory of its largest
        batch. Default: nothing known ({})."""
        return {}

    def check_work(self, patches: Patches, rows: int) -> None:
        """A FormFactorError when ``rows`` rows would take more than MAX_WORK_SECONDS at the
        declared rates, naming the figures and the nearest setting that fits; a
        MemoryShortError when one batch cannot fit in memory."""
        work = self.work(patches, rows)
        if work.get("bytes", 0) > SMALL_BATCH:      # rows on demand ask this for every shot
            check_room(work["bytes"], f"one batch of {self.name}'s work {self.parameters()}",
                       "Lower the knobs that multiply it (resolution, sample points, rays).")
        seconds = self._seconds(work)
        if seconds <= MAX_WORK_SECONDS:
            return
        figures = ", ".join(f"{work[unit]:.3g} {unit}" for unit in self.work_rates if unit in work)
        raise FormFactorError(
            f"{self.name} {self.parameters()}: {rows} rows of {patches.n} patches take about "
            f"{figures}, {seconds / 86400:.3g} days at the rates measured on the benches' "
            f"machine ({_rates(self.work_rates)}); PROSIM refuses work over "
            f"{MAX_WORK_SECONDS / 86400:g} days. {self._nearest(patches, rows)}")

    def _seconds(self, work: dict) -> float:
        cores = worker_count() / 2     # the rates are of the 2-core machine
        return sum(work[unit] / (rate * max(cores, 1.0)) for unit, rate in self.work_rates.items()
                   if unit in work)

    def _nearest(self, patches, rows) -> str:
        """The setting nearest to this one that fits: each integer knob halved until it
        does, the one that keeps the most of its value; or a coarser mesh."""
        best = None
        for name, knob in self.knobs.items():
            if not (knob.integer or knob.even):
                continue
            value = getattr(self, name)
            while value > knob.lo:
                value = max(int(knob.lo), value // 2 - (value // 2) % 2 if knob.even else value // 2)
                changed = dataclasses.replace(self, **{name: value})
                if changed._seconds(changed.work(patches, rows)) <= MAX_WORK_SECONDS:
                    kept = value / getattr(self, name)
                    if best is None or kept > best[0]:
                        best = (kept, f"{name}={value} fits.")
                    break
        return best[1] if best else ("No setting of its knobs fits: mesh coarser (a larger "
                                     "max_edge / --patch-size).")

    @property
    def exact_unoccluded(self) -> bool:
        """Whether it is exact (as ``analytic``) for pairs nothing blocks, with these knobs."""
        return False

    def declared_error(self) -> float:
        """The absolute error in an entry F_ij it declares with these knobs, for pairs
        nothing blocks: 0 where it is exact there (then held to 1e-9 relative).

        Raises
        ------
        NotImplementedError
            For a method that is not exact there and declares no error.
        """
        if self.exact_unoccluded:
            return 0.0
        raise NotImplementedError(f"{self.name}: no declared error for {self.parameters()}")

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

    def _grouped_rows(self, patches, rows, columns, back):
        compute = self._back_rows if back else self._rows
        if columns is None:
            return compute(patches, rows)[0]
        if self.sums_into_columns:
            return compute(patches, rows, columns=columns)[0]
        # the whole rows, then summed into their columns by one sparse (k, n) product (kept
        # while the patches live: element factors ask for it block after block)
        key = "columns " + hashlib.blake2b(columns.astype(np.int64).tobytes()).hexdigest()
        into = cached_on(patches, key, lambda p: csr_matrix(
            (np.ones(p.n), (columns, np.arange(p.n))), shape=(int(columns.max()) + 1, p.n)))
        return (into @ compute(patches, rows)[0].T).T

    @staticmethod
    def _indices(patches, rows) -> np.ndarray:
        rows = np.atleast_1d(np.asarray(rows))
        if rows.ndim != 1 or (len(rows) and rows.dtype.kind not in "iu"):
            raise FormFactorError(f"rows must be patch indices, (b,) int; got {rows.dtype} "
                                  f"{rows.shape}")
        bad = rows[(rows < 0) | (rows >= patches.n)]
        if len(bad):
            raise FormFactorError(f"patch index {bad[0]} is out of range: there are "
                                  f"{patches.n} patches")
        return rows.astype(np.int64)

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

    def exchange(self, patches: Patches, i, j, back: bool = False) -> tuple[np.ndarray, dict]:
        """The exchange of some pairs of patches, and its cost counts: what another method
        may hand its hard pairs to (``nishita`` to ``raycast``).

        Parameters
        ----------
        patches : Patches
        i, j : (b,) int
            The pairs, i < j; with ``back``, in any order.
        back : bool
            From the back of each patch i (through it: transmission).

        Returns
        -------
        values : (b,) or (2, b) float
            A_i F_ij (= A_j F_ji); or A_i F_ij and A_j F_ji apart, for a method that
            integrates over each row's own patch.
        counts : dict
        """
        self._check(patches)
        return self._exchange(patches, i, j, back=back)

    def _exchange(self, patches, i, j, back=False):
        raise NotImplementedError

    def work(self, patches, rows):
        """About rows (n - 1) / 2 pairs (the matrix's upper triangle for rows = n)."""
        return {"pairs": rows * (patches.n - 1) / 2}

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


def _rates(rates: dict) -> str:
    return ", ".join(f"{rate:.2g} {unit}/s" for unit, rate in rates.items())


def _add(totals: dict, counts: dict) -> None:
    for key, value in counts.items():
        totals[key] = totals.get(key, 0) + value
