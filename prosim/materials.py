"""Diffuse materials: reflectance, emission and transmittance per RGB band."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from .errors import MaterialError

BANDS = ("red", "green", "blue")


def _band_triple(material: str, what: str, value) -> tuple[float, float, float]:
    """Validate one per-band quantity: a number (all bands) or three finite numbers."""
    if isinstance(value, (int, float)):
        value = (value,) * 3
    try:
        triple = tuple(float(v) for v in value)
    except (TypeError, ValueError):
        raise MaterialError(
            f"material {material!r}: {what} must be three numbers (r, g, b), got {value!r}"
        ) from None
    if len(triple) != 3:
        raise MaterialError(
            f"material {material!r}: {what} needs one value per band (r, g, b), got {len(triple)}"
        )
    for band, v in zip(BANDS, triple):
        if not math.isfinite(v):
            raise MaterialError(f"material {material!r}: {what} {band} is {v}; use a finite number")
        if v < 0:
            raise MaterialError(
                f"material {material!r}: {what} {band} is {v}; it must be >= 0"
            )
    return triple  # type: ignore[return-value]


@dataclass(frozen=True)
class Material:
    """An ideal diffuse (Lambertian) material.

    Parameters
    ----------
    name : str
        Unique name; patches refer to materials by index, reports by name.
    reflectance : (3,) float
        Diffuse reflectance rho per band, >= 0.
    emission : (3,) float
        Emitted radiosity E per band (power per unit area), >= 0.
    transmittance : (3,) float
        Diffuse transmittance tau per band, >= 0, with rho + tau < 1 per band so that
        every surface absorbs something (the radiosity system stays strictly diagonally
        dominant).
    """

    name: str
    reflectance: tuple[float, float, float] = (0.5, 0.5, 0.5)
    emission: tuple[float, float, float] = (0.0, 0.0, 0.0)
    transmittance: tuple[float, float, float] = field(default=(0.0, 0.0, 0.0))

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name.strip():
            raise MaterialError(f"a material needs a non-empty name, got {self.name!r}")
        rho = _band_triple(self.name, "reflectance", self.reflectance)
        emission = _band_triple(self.name, "emission", self.emission)
        tau = _band_triple(self.name, "transmittance", self.transmittance)
        for band, r, t in zip(BANDS, rho, tau):
            if r + t >= 1.0:
                raise MaterialError(
                    f"material {self.name!r}: reflectance + transmittance in {band} is "
                    f"{r} + {t} = {r + t}; it must be < 1 (every surface absorbs something: that "
                    "keeps the radiosity system strictly diagonally dominant, so that it has "
                    "one solution and the iterations converge): lower one of them"
                )
        object.__setattr__(self, "reflectance", rho)
        object.__setattr__(self, "emission", emission)
        object.__setattr__(self, "transmittance", tau)

    @property
    def is_emitter(self) -> bool:
        return any(e > 0 for e in self.emission)

    @property
    def is_transparent(self) -> bool:
        return any(t > 0 for t in self.transmittance)
