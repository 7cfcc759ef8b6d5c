"""Gathering over links and push-pull (Hanrahan, Salzman & Aupperle 1991), vectorised.

One Jacobi sweep, all three bands at once:

1. *gather*: every node r collects ``G_r = sum over its links F_rs V_rs B_s`` (one sparse
   (N, N) product over the links between nodes, and two thin ones, (N, k) after (k, N),
   over the k links with clusters: :func:`prosim.hierarchical.cluster_links.operators`);
2. *push*: a leaf's irradiance is what it and all its ancestors gathered,
   ``H_leaf = sum over a in ancestors(leaf) G_a`` (a sparse (m, N) product), and its
   radiosity ``B_leaf = E_leaf + rho_leaf H_leaf + tau_leaf H_twin``, where a side of a
   sheet sends on (transmits) what its twin on the other side gathers (equation (4) of
   the original paper; the two sides split together, so every such leaf has a twin);
3. *pull*: every node's radiosity is the area-weighted mean of its leaves' (a sparse
   (N, m) product), so each level is consistent with the leaves.

Sweeps go on until the change of the leaves' power, sum A |dB| over sum A E (max over
bands), is under ``tol``. A node's area is taken as the sum of its leaves' (the same to
rounding), so the pull conserves power exactly.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from scipy import sparse

from ..patches.hierarchy import Hierarchy
from .cluster_links import ClusterLinks, Ends, operators
from .links import Links


@dataclass(frozen=True)
class Gathered:
    """What :func:`gather_push_pull` gives.

    Attributes
    ----------
    leaf_radiosity, leaf_irradiance : (m, 3) float
        Per leaf, in ``hierarchy.leaves`` order.
    node_radiosity : (N, 3) float
    steps : int
    converged : bool
    residual : (steps + 1,) float
    clock : (steps + 1,) float
        ``time.perf_counter()`` at each residual.
    """

    leaf_radiosity: np.ndarray
    leaf_irradiance: np.ndarray
    node_radiosity: np.ndarray
    steps: int
    converged: bool
    residual: np.ndarray
    clock: np.ndarray


def push_matrix(hierarchy: Hierarchy) -> sparse.csr_matrix:
    """(m, N) 0/1: leaf row, ancestor-or-self column."""
    leaves = hierarchy.leaves
    rows, cols = [], []
    row, node = np.arange(len(leaves)), leaves.copy()
    while len(node):                       # one step up per level, all leaves at once
        rows.append(row)
        cols.append(node)
        up = hierarchy.parent[node]
        row, node = row[up >= 0], up[up >= 0]
    rows, cols = np.concatenate(rows), np.concatenate(cols)
    return sparse.csr_matrix((np.ones(len(rows)), (rows, cols)),
                             shape=(len(leaves), len(hierarchy.corners)))


def pull_matrix(push: sparse.csr_matrix, leaf_areas) -> sparse.csr_matrix:
    """(N, m): each node's radiosity as its leaves' area-weighted mean."""
    weighted = push.multiply(np.asarray(leaf_areas)[:, None]).T.tocsr()
    totals = np.asarray(weighted.sum(axis=1)).ravel()
    return sparse.diags(1 / np.where(totals > 0, totals, 1.0)) @ weighted


def gather_push_pull(hierarchy: Hierarchy, links: Links, leaf_areas, tol: float,
                     max_steps: int, start=None, cluster_links: ClusterLinks | None = None,
                     ends: Ends | None = None) -> Gathered:
    """Jacobi sweeps of gather, push and pull to ``tol`` (see the module docstring).

    Parameters
    ----------
    hierarchy : Hierarchy
    links : Links
    leaf_areas : (m,) float
    tol : float
    max_steps : int
    start : (m, 3) float, optional
        Leaf radiosities to start from (default: the emission).
    cluster_links : ClusterLinks, optional
    ends : Ends, optional
        Of this hierarchy, needed with ``cluster_links``.
    """
    p = hierarchy.patches
    leaves = hierarchy.leaves
    n_nodes = len(hierarchy.corners)
    emission = p.emission[hierarchy.patch[leaves]]
    rho = p.reflectance[hierarchy.patch[leaves]]
    tau = p.transmittance[hierarchy.patch[leaves]]
    twin = hierarchy.elements().twin if (p.twin >= 0).any() else np.full(len(leaves), -1)
    sheet = twin >= 0
    tau = np.where(sheet[:, None], tau, 0.0)
    twin = np.where(sheet, twin, np.arange(len(leaves)))
    push = push_matrix(hierarchy)
    pull = pull_matrix(push, leaf_areas)
    transfer = sparse.csr_matrix((links.transfer, (links.receiver, links.source)),
                                 shape=(n_nodes, n_nodes))
    if cluster_links is not None and len(cluster_links):
        emit, gather = operators(cluster_links, ends)
        exchange = lambda b: transfer @ b + gather @ (emit @ b)      # noqa: E731
    else:
        exchange = transfer.__matmul__
    areas = np.asarray(leaf_areas)[:, None]
    power = np.maximum((areas * emission).sum(axis=0), 1e-300)
    b = emission.copy() if start is None else np.array(start, dtype=float)
    node_b = pull @ b
    irradiance = push @ exchange(node_b)
    residual, clock = [], []
    steps, converged = 0, False
    while True:
        new = emission + rho * irradiance + tau * irradiance[twin]
        change = float(np.max((areas * np.abs(new - b)).sum(axis=0) / power))
        residual.append(change)
        clock.append(time.perf_counter())
        b = new
        node_b = pull @ b
        irradiance = push @ exchange(node_b)
        if change <= tol:
            converged = True
            break
        if steps >= max_steps:
            break
        steps += 1
    return Gathered(b, irradiance, node_b, steps, converged, np.array(residual),
                    np.array(clock))


def leaf_ranges(hierarchy: Hierarchy, leaf_radiosity) -> np.ndarray:
    """(N,) float: per node, max - min over the leaves below it of their radiosity (max
    band)."""
    value = np.asarray(leaf_radiosity, dtype=float).max(axis=1)
    push = push_matrix(hierarchy).T.tocsr()                     # (N, m)
    shift = value.max() + 1.0                                   # all entries > 0
    high = push.multiply(value[None, :] + shift).max(axis=1).toarray().ravel()
    low = push.multiply(2 * shift - (value[None, :] + shift)).max(axis=1).toarray().ravel()
    return (high - shift) - (shift - low)
