"""Hierarchical radiosity with clustering (Hanrahan, Salzman & Aupperle 1991; Smits, Arvo &
Greenberg 1994) over the patches' quadtrees and a volume hierarchy of clusters above them.

Every patch is the root of a quadtree (:class:`prosim.patches.Hierarchy`), and the patches
are grouped into clusters by a bounding-volume hierarchy (:mod:`.clusters`). Light is
exchanged along *links* at the level their oracle asks for (:mod:`.refine`):

* between nodes of the quadtrees, each link's form factor exact for the unoccluded pair
  and its visibility a share of shadow rays (:mod:`.links`);
* with a cluster at one end or both, by the members' orientations and places, scaled to a
  rule of the kernel between the ends' sample points (:mod:`.cluster_links`).

The first link is the whole scene with itself; pairs too near for a cluster link are
opened at once, down to exact links between patches, so the start costs about n log n
links, not n^2 (``clusters=False`` starts from every pair of patches instead, as part 1
did). The radiosities come from Jacobi sweeps of gather and push-pull (:mod:`.pushpull`).
Refinement is done first at the emitters' light, then again with the reflected light
(multigridding), up to ``passes`` times. Sheets transmit (a side sends on what its twin
gathers, equation (4) of the original paper); solid transmitting walls are refused so far.

What is exact and what is not: links between nodes are exact for the unoccluded pair, so
without clusters, with ``receive="leaves"``, the furnace holds at every leaf for any eps;
links with clusters are within about 10 % each (0.05 % in the mean), and a coarse
source sends its leaves' mean radiosity with its own mean factor, so with the defaults
the furnace and the energy balance hold to the refinement's error (within 1 % to 2 % in
tests/hierarchical/, which give each figure).

Parameters
----------
eps : float, default 1e-3
    A link is refined while its oracle is over eps times the emitted power (the max band of
    sum A E): a share, so the same eps means the same on any scene's scale.
min_area : float, optional
    Nodes no larger than this (scene units squared) are not split; default 1e-4 of the
    patches' total area.
max_elements : int, default 100 000
    Leaves at most.
max_links : int, default 5 000 000
    Links at most.
oracle : "bf" or "error", default "error"
    BF refinement, or its variant that bounds the factor's own error (see :mod:`.refine`).
receive : "nodes" or "leaves", default "nodes"
    Links end at the node the oracle chose, their light pushed down (Hanrahan et al.), or
    are moved down to the leaves (each leaf then gathers with its own exact factors, and
    the furnace holds at every leaf; more links). See :mod:`.refine`. Measured (``prosim
    bench hierarchical``): a leaf that takes its ancestor's mean factor is off where the
    factor changes across the ancestor, so "leaves" is more accurate per leaf (flat RMS
    0.058 against 0.085 on ``angled_boxes`` at eps 1e-4; the window test's wall monotone
    within 0.13 % against 2.5 %), but no more per second ("nodes" at eps 1e-5: 0.052 in
    30 s, "leaves" at 1e-4: 0.058 in 20 s), and its links grow as leaves^1.6 on ``room``
    (848 664 links for 6 395 leaves at eps 1e-4) where "nodes" grows about linearly;
    "nodes" also keeps the energy balance better (the errors of a link's two ends
    cancel: 0.3 % against 1.9 % on a 2 x 2 x 2 lit box at eps 1e-3). Hence "nodes".
passes : int, default 3
    Refinements at most (the first at the emitters' light, the others at the solution's).
tol, max_steps
    For the sweeps, as :func:`prosim.solve`.
clusters : bool, default True
    Start from the root cluster (True) or from every pair of patches (False).
progress : bool, default False
    Print a line per pass (leaves, links, seconds).
"""
from __future__ import annotations

import time
import warnings
from dataclasses import dataclass

import numpy as np

from ..bounds import Knob, check_knobs
from ..errors import SolverError
from ..formfactors.elements import solid_transmitters
from ..formfactors.visibility import Visibility
from ..patches.hierarchy import Hierarchy
from ..records import Patches, Solution
from .cluster_links import ClusterLinks, Ends, open_near
from .cluster_links import estimate as estimate_clusters
from .clusters import Clusters
from .links import Links, estimate, initial_pairs, node_patches
from .pushpull import gather_push_pull, leaf_ranges
from .refine import ORACLES, RECEIVERS, refine

KNOBS = {
    "eps": Knob(1e-12, 1.0, why="a share of the emitted power"),
    "min_area": Knob(0.0, 1e30, why="an area in scene units squared"),
    "max_elements": Knob(1, 10 ** 8, integer=True, why="leaves at most"),
    "max_links": Knob(1, 10 ** 9, integer=True, why="links at most"),
    "oracle": Knob(choices=ORACLES),
    "receive": Knob(choices=RECEIVERS),
    "passes": Knob(1, 20, integer=True, why="refinements at most"),
    "tol": Knob(1e-14, 1.0, why="a relative change of power"),
    "max_steps": Knob(1, 10 ** 6, integer=True, why="Jacobi sweeps at most"),
    "clusters": Knob(flag=True),
}


@dataclass(frozen=True)
class HierarchicalSolution:
    """What :func:`solve` gives.

    Attributes
    ----------
    solution : Solution
        On the leaves (``solution.patches`` is ``hierarchy.elements()``: render this one);
        its ``irradiance`` is what each leaf gathers.
    patch_radiosity : (n, 3) float
        Each input patch's area mean, comparable with :func:`prosim.solve`'s.
    hierarchy : Hierarchy
    links : Links
        Between nodes of the quadtrees.
    node_radiosity : (N, 3) float
        Every node's radiosity (the area mean of its leaves').
    figures : dict
        nodes, leaves, links (of both kinds), cluster_links, clusters, rays, seconds,
        passes, steps, stopped (why refinement stopped: "converged", "max_elements" or
        "max_links").
    clusters : Clusters or None
        The volume hierarchy over the patches (None with ``clusters=False``).
    cluster_links : ClusterLinks or None
        Links with a cluster at one end or both.
    """

    solution: Solution
    patch_radiosity: np.ndarray
    hierarchy: Hierarchy
    links: Links
    node_radiosity: np.ndarray
    figures: dict
    clusters: Clusters | None = None
    cluster_links: ClusterLinks | None = None


def solve(patches: Patches, eps: float = 1e-3, min_area: float | None = None,
          max_elements: int = 100_000, max_links: int = 5_000_000, oracle: str = "error",
          receive: str = "nodes", passes: int = 3, tol: float = 1e-6,
          max_steps: int = 10_000, clusters: bool = True,
          progress: bool = False) -> HierarchicalSolution:
    """Hierarchical radiosity of ``patches`` (see the module docstring for the knobs)."""
    start = time.perf_counter()
    if not isinstance(patches, Patches):
        raise SolverError(f"hierarchical solve needs prosim Patches, got {type(patches).__name__}")
    total_area = float(patches.areas.sum())
    if min_area is None:
        min_area = 1e-4 * total_area
    knobs = {"eps": eps, "min_area": min_area, "max_elements": max_elements,
             "max_links": max_links, "oracle": oracle, "receive": receive, "passes": passes,
             "tol": tol, "max_steps": max_steps, "clusters": clusters}
    check_knobs("hierarchical", knobs, KNOBS, SolverError)
    solid = solid_transmitters(patches)
    if solid.any():
        names = sorted({patches.materials[k].name for k in np.unique(patches.material[solid])})
        raise SolverError(f"hierarchical: materials {names} transmit light through solid "
                          "walls, and hierarchical radiosity only transmits through sheets "
                          "(prosim.scene.Sheet) so far; make them sheets, or use "
                          "prosim.solve with a form-factor method")
    if max_elements < patches.n:
        raise SolverError(f"hierarchical: max_elements is {max_elements}, fewer than the "
                          f"{patches.n} patches; give at least {patches.n}")
    vis = Visibility.of(patches)
    rays_before = vis.rays
    hierarchy = Hierarchy.of(patches)
    if clusters:
        tree = Clusters.of(patches)
        root = np.array([~0])
        ends = Ends.of(tree, hierarchy)
        node_pairs, cluster_pairs = open_near(ends, root, root)
        links = estimate(hierarchy, node_patches(hierarchy), *node_pairs, vis)
        clinks = estimate_clusters(ends, *cluster_pairs, vis)
    else:
        tree, clinks = None, ClusterLinks.empty()
        links = estimate(hierarchy, node_patches(hierarchy), *initial_pairs(patches), vis)
    power = float((patches.areas[:, None] * patches.emission).sum(axis=0).max())
    threshold = eps * power if power > 0 else np.inf
    node_b = patches.emission.copy()                      # the first pass: the emitters' light
    ranges = None
    leaf_b = None
    steps, done, stopped, rounds = 0, 0, "converged", 0
    history, clock = [], []
    for _ in range(passes):
        refined = refine(hierarchy, links, node_b, threshold, min_area, max_elements,
                         max_links, oracle, receive, ranges, tree, clinks)
        grown = len(refined.hierarchy.corners) > len(hierarchy.corners)
        if leaf_b is not None and grown:            # start from the last pass, pushed down
            leaf_b = refined.node_radiosity[refined.hierarchy.leaves]
        hierarchy, links, stopped = refined.hierarchy, refined.links, refined.stopped
        clinks = refined.cluster_links
        rounds += refined.rounds
        if done and not refined.refined:
            break
        leaf_areas = hierarchy.areas()[hierarchy.leaves]
        gathered = gather_push_pull(hierarchy, links, leaf_areas, tol, max_steps, leaf_b,
                                    clinks, Ends.of(tree, hierarchy) if clusters else None)
        node_b, leaf_b = gathered.node_radiosity, gathered.leaf_radiosity
        ranges = leaf_ranges(hierarchy, leaf_b)
        steps += gathered.steps
        history.append(gathered.residual)
        clock.append(gathered.clock - start)
        done += 1
        if progress:
            print(f"hierarchical pass {done}: {len(hierarchy.leaves)} leaves, "
                  f"{len(links) + len(clinks)} links ({len(clinks)} with clusters), "
                  f"{gathered.steps} sweeps, {time.perf_counter() - start:.1f} s", flush=True)
        if stopped != "converged":
            break
    if stopped != "converged":
        warnings.warn(f"hierarchical: refinement stopped at {stopped} (max_elements "
                      f"{max_elements}, max_links {max_links}; {len(hierarchy.leaves)} leaves, "
                      f"{len(links) + len(clinks)} links) before every link was under eps "
                      f"{eps:g}; the solution is that of the links kept. Raise {stopped} or "
                      "eps", ResourceWarning, stacklevel=2)
    elements = hierarchy.elements()
    seconds = time.perf_counter() - start
    figures = {"nodes": len(hierarchy.corners), "leaves": len(hierarchy.leaves),
               "links": len(links) + len(clinks), "cluster_links": len(clinks),
               "clusters": 0 if tree is None else len(tree), "rays": vis.rays - rays_before,
               "seconds": seconds, "passes": done, "rounds": rounds, "steps": steps,
               "stopped": stopped}
    solution = Solution(gathered.leaf_radiosity, elements.areas, "hierarchical", knobs, steps,
                        gathered.converged, seconds,
                        {"residual": np.concatenate(history),
                         "seconds": np.concatenate(clock)}, patches=elements,
                        irradiance=gathered.leaf_irradiance)
    return HierarchicalSolution(solution, gathered.node_radiosity[:patches.n], hierarchy,
                                links, gathered.node_radiosity, figures, tree, clinks)


__all__ = ["HierarchicalSolution", "Links", "solve", "KNOBS"]
