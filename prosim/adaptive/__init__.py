"""Substructuring and adaptive subdivision: a stage over form factors and solvers.

Patches shoot, elements receive (Cohen, Greenberg, Immel & Brock 1986): the patches'
system is solved with factors gathered from their elements', and each element takes its
radiosity from the patches' in one gather (:mod:`~prosim.adaptive.substructure`, with the
element factors of :mod:`prosim.formfactors.elements`). :func:`refine` is the adaptive
loop (:mod:`~prosim.adaptive.refine`): split where the light changes (the criteria of
:mod:`~prosim.adaptive.criteria`: the worst change between neighbours, :func:`contrast`,
or each element's share of the squared error, :func:`local_error`), compute the new
elements' rows only, solve again. :func:`mesh_error` (:mod:`~prosim.adaptive.error`)
measures a mesh against a finer one (``prosim bench adaptive``).
"""
from .criteria import (CRITERIA, DEFAULT_THRESHOLDS, HALVING_RATIO, contrast, direct_light,
                       local_error, split_axes)
from .error import mesh_error
from .refine import Refined, refine
from .substructure import Substructured, substructure

__all__ = ["substructure", "Substructured", "refine", "Refined", "mesh_error", "contrast",
           "local_error", "split_axes", "direct_light", "CRITERIA", "DEFAULT_THRESHOLDS",
           "HALVING_RATIO"]
