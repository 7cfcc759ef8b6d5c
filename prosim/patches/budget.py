"""How many patches a mesh will get, estimated before it is made: so that a thin feature or
a tiny ``max_edge`` is refused at once (naming the feature and what would fit) instead of
exhausting the memory. :func:`prosim.patches.meshing.make_patches` plans with it after the
chains are cut and before any region is meshed.

A thin strip's edges are cut into pieces at most ``STRIP_PIECE`` times its width (so its
patches are not needles), so a feature 1e-6 thick would make billions.
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import MeshError
from .regions import Region

MAX_PATCHES = 1_000_000
"""The most patches :func:`make_patches` makes. Beyond it the form factors alone (n^2 single
floats) would need 4 TB, and the methods that avoid the matrix would take days; the count is
estimated after the chains are cut and before any region is meshed, so a thin feature or a
tiny ``max_edge`` is refused at once instead of exhausting the memory."""
MAX_CHAIN_PIECES = 100_000  # no edge is cut finer: the regions beside it would get as many
STRIP_PIECE = 3.0           # a thin strip's edges are cut into pieces at most this times its width
AREA_PER_TRIANGLE = 0.3     # mean area of the triangles Triangle makes, in max_edge^2 (measured)
TRIANGLES_PER_BOUNDARY_PIECE = 3.0  # ... and triangles per boundary piece where those are short


def quad_sides(region: Region, chains, V):
    """For a convex quadrilateral region without holes, its 4 sides as lists of
    (chain key, walked-from corner); else None."""
    if len(region.loops) != 1:
        return None
    loop = region.loops[0]
    uv = region.to_2d(V[loop])
    m = len(loop)
    turn = []
    for i in range(m):
        d1 = uv[i] - uv[i - 1]
        d2 = uv[(i + 1) % m] - uv[i]
        c = d1[0] * d2[1] - d1[1] * d2[0]
        turn.append(c / (np.linalg.norm(d1) * np.linalg.norm(d2)))
    geometric = [i for i in range(m) if abs(turn[i]) > 1e-9]
    if len(geometric) != 4 or any(turn[i] < 0 for i in geometric):
        return None
    sides = []
    for j in range(4):
        start, end = geometric[j], geometric[(j + 1) % 4]
        side, i = [], start
        while i != end:
            a, b = loop[i], loop[(i + 1) % m]
            side.append(((min(a, b), max(a, b)), a))
            i = (i + 1) % m
        sides.append(side)
    return sides


class MeshPlan:
    """How finely every chain will be cut, and about how many patches every region will get,
    as functions of ``max_edge`` and of the narrowest strip width: cheap to evaluate many
    times, so the error for a mesh too fine can say what would fit."""

    def __init__(self, scene, regions, chains, V, quads, sides=1):
        self.scene, self.regions, self.sides = scene, regions, sides
        self.keys = list(chains)
        index = {key: i for i, key in enumerate(self.keys)}
        self.length = np.array([chains[key].length for key in self.keys])
        self.across = np.full(len(self.keys), np.inf)  # the narrowest strip along each chain
        self.strip = np.full(len(self.keys), -1)       # ... and the region that is that strip
        self.size = np.zeros((len(regions), 2))        # (long, short) extent of every region
        grid, grid_chain = [], []                      # (4 g,): side number, chain of that side
        self.grid_region = []
        edge_region, edge_chain = [], []
        for region in regions:
            if not np.isfinite(region.normal).all():
                raise MeshError(self._degenerate(region, V))
            for loop in region.loops:
                for a, b in zip(loop, loop[1:] + loop[:1]):
                    edge_region.append(region.index)
                    edge_chain.append(index[(min(a, b), max(a, b))])
            uv = np.concatenate([region.to_2d(V[loop]) for loop in region.loops]) \
                if region.loops else np.zeros((1, 2))
            self.size[region.index] = np.sort(np.ptp(uv, axis=0))[::-1]
            quad = quad_sides(region, chains, V)
            if quad is None:
                continue
            lengths = [sum(chains[k].length for k, _ in side) for side in quad]
            self.size[region.index] = sorted(lengths[:2], reverse=True)
            for i, side in enumerate(quad):
                across = min(lengths[(i + 1) % 4], lengths[(i + 3) % 4])
                for key, _ in side:
                    c = index[key]
                    if across < self.across[c]:
                        self.across[c], self.strip[c] = across, region.index
            if quads and not region.imprints:
                g = len(self.grid_region)
                self.grid_region.append(region.index)
                for i, side in enumerate(quad):
                    grid.extend([4 * g + i] * len(side))
                    grid_chain.extend(index[key] for key, _ in side)
        self.grid = np.array(grid, dtype=np.int64)
        self.grid_chain = np.array(grid_chain, dtype=np.int64)
        self.grid_region = np.array(self.grid_region, dtype=np.int64)
        self.edge_region = np.array(edge_region, dtype=np.int64)
        self.edge_chain = np.array(edge_chain, dtype=np.int64)
        self.area = np.array([region.area for region in regions])

    def pieces(self, max_edge, thinnest=0.0) -> np.ndarray:
        """(c,) float: the pieces every chain is cut into, strips narrower than ``thinnest``
        taken as that wide."""
        target = np.minimum(max_edge, STRIP_PIECE * np.maximum(self.across, thinnest))
        return np.maximum(1.0, np.ceil(self.length / target - 1e-9))

    def patches(self, pieces, max_edge) -> np.ndarray:
        """(r,) float: about how many patches every region gets from chains cut into ``pieces``.

        A structured grid gets the product of its sides' pieces; Triangle fills any other
        region with triangles of about AREA_PER_TRIANGLE max_edge^2, and with about
        TRIANGLES_PER_BOUNDARY_PIECE per boundary piece where those are shorter (the mesh
        grades from them inwards)."""
        n = len(self.regions)
        boundary = np.bincount(self.edge_region, weights=pieces[self.edge_chain], minlength=n)
        estimate = np.maximum(self.area / (AREA_PER_TRIANGLE * max_edge ** 2),
                              TRIANGLES_PER_BOUNDARY_PIECE * boundary)
        if len(self.grid_region):
            sides = np.bincount(self.grid, weights=pieces[self.grid_chain],
                                minlength=4 * len(self.grid_region)).reshape(-1, 4)
            grid = (sides[:, 0] == sides[:, 2]) & (sides[:, 1] == sides[:, 3])
            estimate[self.grid_region[grid]] = sides[grid, 0] * sides[grid, 1]
        return estimate

    def total(self, max_edge, thinnest=0.0) -> float:
        """About how many patches the whole surface gets, both sides of sheets counted."""
        return self.sides * float(self.patches(self.pieces(max_edge, thinnest), max_edge).sum())

    def check(self, pieces, max_edge, budget):
        estimate = self.patches(pieces, max_edge)
        total = self.sides * float(estimate.sum())
        if total > budget:
            raise MeshError(self._too_many(estimate, total, max_edge, budget))
        worst = int(np.argmax(pieces)) if len(pieces) else 0
        if len(pieces) and pieces[worst] > MAX_CHAIN_PIECES:
            raise MeshError(self._chain_too_fine(worst, pieces[worst], max_edge))

    # the errors -------------------------------------------------------------------------
    def _too_many(self, estimate, total, max_edge, budget) -> str:
        left = "" if budget == MAX_PATCHES else f"the {max(budget, 0):,} left of "
        head = (f"make_patches(max_edge={max_edge:.3g}) would make about {total:.3g} patches"
                f"{' on the sheets (both sides)' if self.sides == 2 else ''}, more than "
                f"{left}MAX_PATCHES = {MAX_PATCHES:,} (the form factors of more would need "
                "terabytes)")
        big = int(np.argmax(estimate))
        strip_limited = STRIP_PIECE * self.across < max_edge
        if self.total(max_edge, thinnest=max_edge) <= budget and strip_limited.any():
            # the thin strips alone are to blame: find how thick they would have to be
            c = int(np.argmin(np.where(strip_limited, self.across, np.inf)))
            thin, width = int(self.strip[c]), float(self.across[c])
            need = _smallest_fit(lambda w: self.total(max_edge, w) <= budget, width, max_edge)
            beside = "" if big == thin else (
                f", and {self._describe(big)} beside it about {estimate[big]:.2g} patches")
            fix = (f"Make that feature (and any as thin) at least {need:.2g} {self._thick}, or "
                   "remove it"
                   if not self._facet(thin) else
                   f"It is a facet of a curved surface, about sqrt(8 radius tolerance) wide: give "
                   f"the scene a larger tolerance than {self.scene.tolerance:.3g}")
            return (f"{head}: {self._describe(thin)} is a strip only {width:.3g} wide, whose "
                    f"edges are cut into pieces at most {STRIP_PIECE:g} times its width (so "
                    f"its patches are not needles){beside}. {fix}")
        # too fine a max_edge (and perhaps thin strips besides)
        largest = max(float(self.size.max()), max_edge)
        edge = _smallest_fit(lambda e: self.total(e, thinnest=e) <= budget, max_edge, largest)
        also = ""
        if self.total(edge) > budget and strip_limited.any():
            c = int(np.argmin(np.where(strip_limited, self.across, np.inf)))
            need = _smallest_fit(lambda w: self.total(edge, w) <= budget, self.across[c], edge)
            also = (f", and make the features at least {need:.2g} {self._thick} (the thinnest, "
                    f"{self._describe(int(self.strip[c]))}, is {self.across[c]:.3g})")
        return (f"{head}: the most, about {estimate[big]:.2g}, on {self._describe(big)}. "
                f"Give a max_edge of at least {edge:.2g}{also}")

    def _chain_too_fine(self, c, pieces, max_edge) -> str:
        head = (f"make_patches(max_edge={max_edge:.3g}) would cut an edge {self.length[c]:.3g} "
                f"long into {pieces:,.0f} "
                f"pieces, more than MAX_CHAIN_PIECES = {MAX_CHAIN_PIECES:,}")
        if self.strip[c] >= 0 and STRIP_PIECE * self.across[c] < max_edge:
            need = self.length[c] / (STRIP_PIECE * MAX_CHAIN_PIECES)
            return (f"{head}: it is the edge of {self._describe(int(self.strip[c]))}, a strip "
                    f"only {self.across[c]:.3g} wide. Make that feature at least "
                    f"{_round_up(need):.2g} {self._thick}, or remove it")
        return (f"{head}. Give a max_edge of at least "
                f"{_round_up(self.length[c] / MAX_CHAIN_PIECES):.2g}")

    def _degenerate(self, region, V) -> str:
        scene = self.scene
        size = float(np.ptp(V, axis=0).max())
        centre = V[scene.triangles[region.triangles]].mean(axis=(0, 1))
        where = (np.round(centre, 6) + 0.0).tolist()   # + 0.0: no -0.0
        return (f"{self._owner(region)} has faces too small for their planes to be told apart "
                f"(triangles under 1e-12 of the scene's size squared), {region.area:.2g} in "
                f"all, near {where}; make that feature at least {_round_up(2e-6 * size):.2g} "
                f"{self._thick}, or remove it")

    def _owner(self, region) -> str:
        """'solid 'box' (material 'light')'."""
        scene = self.scene
        solids = []
        for face in np.unique(scene.triangle_face[region.triangles]):
            solid = scene.face_solid[face] if 0 <= face < len(scene.face_solid) else -1
            if 0 <= solid < len(scene.solid_names):
                name = scene.solid_names[solid]
                if name not in solids:
                    solids.append(name)
        noun = "sheet" if self.sides == 2 else "solid"
        material = scene.materials[region.material].name \
            if region.material < len(scene.materials) else region.material
        return (f"{noun} {', '.join(map(repr, solids))} " if solids else "a surface ") + \
            f"(material {material!r})"

    @property
    def _thick(self) -> str:
        return "wide" if self.sides == 2 else "thick"

    def _facet(self, r) -> bool:
        """Whether region ``r`` is one facet of a curved B-rep face: another region of that
        face lies in another plane."""
        scene, region = self.scene, self.regions[r]
        faces = np.unique(scene.triangle_face[region.triangles])
        same = np.flatnonzero(np.isin(scene.triangle_face, faces))
        if not hasattr(self, "_triangle_region"):
            self._triangle_region = np.full(len(scene.triangles), -1)
            for other in self.regions:
                self._triangle_region[other.triangles] = other.index
        normals = np.array([self.regions[k].normal for k in np.unique(self._triangle_region[same])])
        return bool(np.any(normals @ region.normal < 1 - 1e-9))

    def _describe(self, r) -> str:
        """'the 1 x 1e-06 face of solid 'box' (material 'light')'."""
        long, short = self.size[r]
        return f"the {long:.3g} x {short:.3g} face of {self._owner(self.regions[r])}"


def _smallest_fit(fits, lo, hi) -> float:
    """About the smallest x in [lo, hi] with fits(x), rounded up, for fits monotone in x."""
    if not fits(hi):
        return hi
    lo, hi = math.log(lo), math.log(hi)
    for _ in range(50):
        mid = (lo + hi) / 2
        lo, hi = (lo, mid) if fits(math.exp(mid)) else (mid, hi)
    return _round_up(math.exp(hi))


def _round_up(x: float) -> float:
    """``x`` rounded up to two significant digits."""
    step = 10.0 ** (math.floor(math.log10(x)) - 1)
    return math.ceil(x / step - 1e-9) * step
