"""Inverse lighting design: gradients of the radiosity solution (jax) and optimisers (nlopt).

Beyond the original system: how bright should each luminaire be, or what reflectance should
the walls have, to reach a target with the least power?
"""
from .differentiable import float64, radiosity_function

__all__ = ["radiosity_function", "float64"]
