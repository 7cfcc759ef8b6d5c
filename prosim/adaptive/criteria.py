"""Where the light changes: the subdivision criteria of adaptive refinement.

Each looks at the elements' solution (luminance, as an eye would see it, clipped at the
picture's white) and says how much the light changes across each element:

- :func:`contrast`: the worst difference between an element and the neighbours of its
  smoothing group (the ``max`` criterion);
- :func:`local_error`: each element's share of a flat picture's squared error, from its
  gradient and the direct light sampled at its corners (the ``rms`` criterion);
- :func:`split_axes`: which way to split each quad (across the one direction the light
  changes along, or into four).
"""
from __future__ import annotations

import numpy as np
from scipy import sparse

from ..patches.hierarchy import Hierarchy
from ..patches.smoothing import smoothing_groups
from ..photometry import LUMINANCE

CRITERIA = ("max", "rms")
DEFAULT_THRESHOLDS = {"max": 0.1, "rms": 1e-3}
HALVING_RATIO = 2.0     # halve where the light changes this many times more along one axis


def _corner_sharing(elements) -> tuple[np.ndarray, np.ndarray]:
    """Each used corner's element and its (vertex, smoothing group) class: elements of one
    class share that corner within one smoothing group (see
    :func:`prosim.patches.smoothing.smoothing_groups`). Two (k,) int arrays."""
    corners = elements.corners
    used = corners >= 0
    owner = np.broadcast_to(np.arange(elements.n)[:, None], corners.shape)[used]
    keys = np.stack([corners[used], smoothing_groups(elements)[owner]], axis=1)
    return owner, np.unique(keys, axis=0, return_inverse=True)[1].ravel()


def contrast(elements, radiosity: np.ndarray, white: float) -> np.ndarray:
    """(m,) float: for each element, the largest difference of luminance between the
    elements of its own smoothing group (its planar region, or the facets of one curved
    face; see :func:`prosim.patches.smoothing.smoothing_groups`) that share one of its
    corners, over ``white`` (the luminance shown near white): how much the light changes
    across it. An element with no such neighbour gets inf: nothing tells how the light
    changes across it, so it is split once to find out."""
    luminance = radiosity @ LUMINANCE
    owner, group = _corner_sharing(elements)
    high = np.full(group.max() + 1, -np.inf)
    low = np.full(group.max() + 1, np.inf)
    np.maximum.at(high, group, luminance[owner])
    np.minimum.at(low, group, luminance[owner])
    spread = np.zeros(elements.n)
    np.maximum.at(spread, owner, high[group] - low[group])
    sharing = np.bincount(group, minlength=group.max() + 1)[group]     # elements per corner
    alone = np.bincount(owner, weights=sharing > 1, minlength=elements.n) == 0
    return np.where(alone, np.inf, spread / white)


def direct_light(hierarchy: Hierarchy, factors: np.ndarray,
                 patch_radiosity: np.ndarray) -> np.ndarray:
    """(m, 5) float: the luminance each element's samples reflect straight from the
    emitting patches at their radiosity ``patch_radiosity`` ((n, 3), the patches' solution;
    ``factors`` from :func:`prosim.formfactors.elements.emitter_factors`, on every leaf).
    With the emitters' radiosity, not only their emission, a furnace (every wall emits)
    shows the uniform light it has."""
    patches = hierarchy.patches
    emitters = np.flatnonzero(patches.emission.max(axis=1) > 0)
    arriving = factors @ np.asarray(patch_radiosity)[emitters]             # (m, 5, 3)
    reflectance = patches.reflectance[hierarchy.patch[hierarchy.leaves]]
    return (arriving * reflectance[:, None, :]) @ LUMINANCE


def local_error(elements, radiosity: np.ndarray, white: float,
                direct: np.ndarray | None = None) -> np.ndarray:
    """(m,) float: how much the shown luminance (clipped at ``white``) varies over each
    element, as the mean square of its difference from the element's own value,
    (1/A_e) integral over e of (L(x) - L_e)^2 dA, over white^2: what a flat element's
    area adds to a picture's squared error.

    The larger of two estimates:

    * the element's gradient, by least squares from the luminance of the neighbours of its
      smoothing group that share a corner (as :func:`contrast` finds them), spread over
      the element: a linear field g.x varies over a polygon with mean square
      sum_k (g.(p_k - c))^2 / 12 over its corners p_k (exact for triangles and
      parallelograms);
    * the direct light at its corners (``direct``, (m, 5) from :func:`direct_light`),
      which sees a shadow edge or a lamp's falloff inside the element.

    An element with no neighbour in its group gets inf, as in :func:`contrast`: nothing
    tells how the light changes across it, so it is split once to find out."""
    own = radiosity @ LUMINANCE
    luminance = np.minimum(own, white)
    gradient, alone = _gradients(elements, luminance)
    corners = elements.polygons() - elements.centroids[:, None]             # (m, 4, 3)
    used = elements.corners >= 0
    linear = np.where(used, np.einsum("mkx,mx->mk", corners, gradient), 0.0)
    estimate = (linear ** 2).sum(axis=1) / 12
    if direct is not None:
        sampled = np.where(used, _shown_at_corners(own, white, direct) - luminance[:, None],
                           0.0)
        estimate = np.maximum(estimate, (sampled ** 2).sum(axis=1) / 12)
    return np.where(alone, np.inf, estimate / white ** 2)


def _shown_at_corners(own, white, direct):
    """(m, 4): the luminance shown at each element's corner samples: its own, changed by
    the direct light there against its centre's, clipped at white."""
    return np.minimum(own[:, None] + direct[:, 1:] - direct[:, :1], white)


def _gradients(elements, luminance):
    """(m, 3) float: each element's luminance gradient in its plane, by least squares from
    the neighbours of its smoothing group that share a corner; and (m,) bool: the elements
    with no such neighbour (their gradient is 0: nothing tells)."""
    owner, group = _corner_sharing(elements)
    incidence = sparse.csr_matrix((np.ones(len(owner)), (owner, group)),
                              shape=(elements.n, group.max() + 1))
    pairs = sparse.triu(incidence @ incidence.T, k=1).tocoo()
    a = np.concatenate([pairs.row, pairs.col])
    b = np.concatenate([pairs.col, pairs.row])
    normal = elements.normals
    offset = elements.centroids[b] - elements.centroids[a]
    offset -= np.einsum("ij,ij->i", offset, normal[a])[:, None] * normal[a]
    moments = np.zeros((elements.n, 3, 3))
    np.add.at(moments, a, offset[:, :, None] * offset[:, None, :])
    rhs = np.zeros((elements.n, 3))
    np.add.at(rhs, a, offset * (luminance[b] - luminance[a])[:, None])
    # no information along the normal (nor along a lone neighbour's line): a small ridge,
    # in proportion to each element's spread of neighbours, keeps the systems regular
    ridge = 1e-9 + 1e-6 * np.einsum("mii->m", moments)
    system = moments + (ridge + 1.0)[:, None, None] * normal[:, :, None] * normal[:, None, :] + \
        ridge[:, None, None] * np.eye(3)
    gradient = np.linalg.solve(system, rhs[:, :, None])[:, :, 0]
    return gradient, np.bincount(a, minlength=elements.n) == 0


def split_axes(tree: Hierarchy, radiosity: np.ndarray, white: float,
               direct: np.ndarray | None = None, min_edge: float = 0.0,
               ratio: float = HALVING_RATIO, aspect: float = 8.0,
               elements=None) -> np.ndarray:
    """(m,) int: how to split each element (leaf) of ``tree``, as
    :meth:`Hierarchy.subdivide` takes it: -1 into four, 0 or 1 halved across that axis.

    A quad is halved across the axis along which the shown luminance (clipped at
    ``white``) changes more than ``ratio`` times as much as along the other: by its
    gradient (as :func:`local_error` estimates it), or by the direct light at its corners
    (``direct``, (m, 5) from :func:`direct_light`) where that changes more. Halving then
    removes most of the change for one element more, where four children would take
    three. A quad is also halved when only one of its axes is longer than ``min_edge``,
    and never into children more than ``aspect`` times as long as wide. ``elements``:
    ``tree.elements()``, where the caller has it already."""
    leaves = tree.leaves
    lengths = tree.axis_lengths()[leaves]
    long = lengths > min_edge * (1 + 1e-9)
    out = np.full(len(leaves), -1)
    if np.isfinite(ratio):                 # ratio = inf: min_edge's rule alone
        own = np.asarray(radiosity) @ LUMINANCE
        elements = tree.elements() if elements is None else elements
        gradient, _ = _gradients(elements, np.minimum(own, white))
        change = np.abs(np.einsum("mkx,mx->mk", tree.axis_vectors(leaves), gradient))
        if direct is not None:
            a, b, c, d = _shown_at_corners(own, white, direct).T
            change = np.maximum(change, np.abs(np.stack([b - a + c - d, c - b + d - a],
                                                        axis=1)) / 2)
        slim = lengths / 2 * aspect >= lengths[:, ::-1]       # halving keeps the aspect
        for axis in (0, 1):
            out[(change[:, axis] > ratio * change[:, 1 - axis]) & long[:, axis] &
                slim[:, axis]] = axis
    for axis in (0, 1):
        out[long[:, axis] & ~long[:, 1 - axis]] = axis
    out[tree.corners[leaves, 3] < 0] = -1
    return out
