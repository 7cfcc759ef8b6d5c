"""Inverse lighting design: gradients of the radiosity solution (jax) and optimisers (nlopt).

Beyond the original system: how bright should each luminaire be, or how light the walls, to
reach a target with the least light (:mod:`.lighting`, ``prosim design``)? And which knobs
of a form-factor method are fastest within an error bound (:mod:`.knobs`)?
"""
from .differentiable import float64, radiosity_function
from .knobs import Tuned, tune
from .lighting import (DesignError, LightingModel, Outcome, Variable, mean_over, optimise,
                       part, uniformity)

__all__ = ["radiosity_function", "float64", "LightingModel", "Variable", "part", "mean_over",
           "uniformity", "optimise", "Outcome", "DesignError", "tune", "Tuned"]
