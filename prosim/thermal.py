"""Radiative heat transfer in SI units: enclosures of grey, diffuse, opaque surfaces.

The net-radiation method (Hottel; Modest, *Radiative Heat Transfer*, ch. 5) on PROSIM's
patches and form factors, the same equation as the radiosity method's with emission made
of temperature. Each patch i has a radiosity J_i (W/m^2: all that leaves it, emitted and
reflected) and an irradiation H_i (all that arrives):

    H_i = sum_j F_ij J_j,    J_i = eps_i sigma T_i^4 + (1 - eps_i) H_i,    q_i = J_i - H_i,

q_i the net heat flux leaving it (W/m^2). A surface (a material of the patches, by name)
is given one of

- its **temperature** T (K): J follows;
- its net **heat flux** q (W/m^2, leaving; 0 for a re-radiating, adiabatic wall): its
  temperature follows from sigma T^4 = J + (1 - eps) / eps q;
- its total **heat rate** Q (W, leaving) with one temperature for all its patches, which
  follows: a floating surface, as a radiation shield (Q = 0 over both its faces, given as
  one surface of two materials' patches, see ``parts``).

Scene units are metres. The emissivity is the surface's own (grey, so also its
absorptivity, and opaque, so its reflectivity is 1 - eps); the patches' materials give only
the grouping. At least one surface needs a temperature: with fluxes alone the temperatures
are fixed only up to a constant.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from .errors import ProsimError
from .records import FormFactors, Patches

SIGMA = 5.670374419e-8          # Stefan-Boltzmann, W m^-2 K^-4 (CODATA 2018, exact in SI)


class ThermalError(ProsimError, ValueError):
    """A heat-transfer problem is malformed: a surface without a condition or with two, an
    emissivity out of (0, 1], factors that do not fit the patches."""


@dataclass(frozen=True)
class Surface:
    """A grey diffuse opaque surface and what is known of it (exactly one of temperature,
    heat_flux, heat_rate).

    Parameters
    ----------
    name : str
        The surface's name, and the material of its patches unless ``parts`` names others.
    emissivity : float, 0 < emissivity <= 1, or mapping of part to float
        A mapping gives each part its own (a shield's two faces).
    temperature : float, optional
        K, above 0.
    heat_flux : float, optional
        Net W/m^2 leaving each of its patches.
    heat_rate : float, optional
        Net W leaving the whole surface, at one (unknown) temperature.
    parts : sequence of str, optional
        The materials of its patches, where more than its own name: a shield's two faces.
    """

    name: str
    emissivity: float | Mapping[str, float]
    temperature: float | None = None
    heat_flux: float | None = None
    heat_rate: float | None = None
    parts: Sequence[str] = field(default=())
    emissivities: Mapping[str, float] = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        given = [k for k in ("temperature", "heat_flux", "heat_rate")
                 if getattr(self, k) is not None]
        if len(given) != 1:
            raise ThermalError(f"surface {self.name!r}: give exactly one of temperature, "
                               f"heat_flux and heat_rate (got {given or 'none'})")
        names = tuple(self.parts) or (self.name,)
        values = self.emissivity if isinstance(self.emissivity, Mapping) else \
            dict.fromkeys(names, self.emissivity)
        if set(values) != set(names):
            raise ThermalError(f"surface {self.name!r}: emissivities for {sorted(values)}, "
                               f"but its parts are {sorted(names)}; give one for each")
        for part, value in values.items():
            if not (isinstance(value, (int, float)) and 0 < value <= 1):
                raise ThermalError(f"surface {self.name!r}: emissivity {value!r} of "
                                   f"{part!r} is outside (0, 1]")
        object.__setattr__(self, "emissivities", values)
        if self.temperature is not None and not self.temperature > 0:
            raise ThermalError(f"surface {self.name!r}: temperature {self.temperature!r} K; "
                               "give kelvin above 0")


@dataclass(frozen=True)
class ThermalSolution:
    """What :func:`exchange` gives.

    Attributes
    ----------
    radiosity, irradiation, heat_flux, temperature : (n,) float
        Per patch: J and H (W/m^2), q = J - H (W/m^2, leaving), T (K).
    surfaces : dict
        Per surface name: ``area`` (m^2), ``heat_rate`` (W, leaving), ``heat_flux`` (its
        area mean, W/m^2) and ``temperature`` (its area mean, K).
    balance : float
        Sum of the heat rates over all surfaces (W): 0 in a closed enclosure, to the form
        factors' row-sum error.
    """

    radiosity: np.ndarray
    irradiation: np.ndarray
    heat_flux: np.ndarray
    temperature: np.ndarray
    surfaces: Mapping[str, dict]
    balance: float


def exchange(patches: Patches, factors, surfaces: Sequence[Surface]) -> ThermalSolution:
    """Heat exchange by radiation between the patches' surfaces (see the module's text).

    Parameters
    ----------
    patches : Patches
        Their materials' names group them into surfaces.
    factors : FormFactors or (n, n) float
        F_ij between the patches (from :func:`prosim.form_factors`; a method that sees
        occlusion where something may block).
    surfaces : sequence of Surface
        One for every material of the patches.

    Returns
    -------
    ThermalSolution
    """
    matrix = factors.matrix if isinstance(factors, FormFactors) else np.asarray(factors, float)
    n = patches.n
    if matrix.shape != (n, n) or not np.all(np.isfinite(matrix)):
        raise ThermalError(f"form factors of shape {matrix.shape} for {n} patches; give the "
                           "FormFactors of these patches (prosim.form_factors(patches, ...))")
    owner, eps = _owners(patches, surfaces)
    floating = [k for k, s in enumerate(surfaces) if s.heat_rate is not None]
    if not any(s.temperature is not None for s in surfaces):
        raise ThermalError("no surface has a temperature: with heat fluxes alone the "
                           "temperatures are fixed only up to a constant; give one surface "
                           "its temperature")
    # unknowns: J per patch, then sigma T^4 per floating surface
    size = n + len(floating)
    system, right = np.zeros((size, size)), np.zeros(size)
    net = np.eye(n) - matrix                                   # q = (I - F) J
    given_flux = np.array([surfaces[k].heat_flux is not None for k in owner])
    given_t = np.array([surfaces[k].temperature is not None for k in owner])
    # a flux row: (I - F) J = q; the others: J - (1 - eps) F J - eps sigma T^4 = 0
    system[:n, :n] = np.where(given_flux[:, None], net,
                              np.eye(n) - (1 - eps)[:, None] * matrix)
    right[:n] = np.where(given_flux, [surfaces[k].heat_flux or 0.0 for k in owner],
                         eps * SIGMA * np.array([surfaces[k].temperature or 0.0
                                                 for k in owner]) ** 4 * given_t)
    for row, k in enumerate(floating):
        mine = np.flatnonzero(owner == k)
        system[mine, n + row] = -eps[mine]
    for row, k in enumerate(floating):                        # sum A q = Q
        mine = owner == k
        system[n + row, :n] = patches.areas[mine] @ net[mine]
        right[n + row] = surfaces[k].heat_rate
    solution = np.linalg.solve(system, right)
    radiosity = solution[:n]
    irradiation = matrix @ radiosity
    flux = radiosity - irradiation
    emitted = np.empty(n)                                      # sigma T^4 per patch
    for k, s in enumerate(surfaces):
        mine = owner == k
        if s.temperature is not None:
            emitted[mine] = SIGMA * s.temperature ** 4
        elif s.heat_rate is not None:
            emitted[mine] = solution[n + floating.index(k)]
        else:
            emitted[mine] = radiosity[mine] + (1 - eps[mine]) / eps[mine] * flux[mine]
    if np.any(emitted < 0):
        raise ThermalError("the heat fluxes given ask for a surface below 0 K (more heat "
                           "leaving it than the others can supply); check their signs")
    temperature = (emitted / SIGMA) ** 0.25
    table = {}
    for k, s in enumerate(surfaces):
        mine = owner == k
        area = float(patches.areas[mine].sum())
        rate = float(patches.areas[mine] @ flux[mine])
        table[s.name] = {"area": area, "heat_rate": rate, "heat_flux": rate / area,
                         "temperature": float(patches.areas[mine] @ temperature[mine] / area)}
    return ThermalSolution(radiosity, irradiation, flux, temperature, table,
                           float(sum(v["heat_rate"] for v in table.values())))


def _owners(patches: Patches, surfaces: Sequence[Surface]) -> tuple[np.ndarray, np.ndarray]:
    """(n,) int: the surface of each patch, by its material's name; (n,) float: its
    emissivity."""
    of_material = {}
    for k, s in enumerate(surfaces):
        if not isinstance(s, Surface):
            raise ThermalError(f"{s!r} is not a prosim.thermal.Surface")
        for part in tuple(s.parts) or (s.name,):
            if part in of_material:
                raise ThermalError(f"material {part!r} belongs to two surfaces, "
                                   f"{surfaces[of_material[part]].name!r} and {s.name!r}")
            of_material[part] = k
    names = [m.name for m in patches.materials]
    missing = sorted({names[m] for m in np.unique(patches.material)} - set(of_material))
    if missing:
        raise ThermalError(f"no surface for the materials {missing}; give each a Surface "
                           "(name, emissivity and a temperature, heat_flux or heat_rate)")
    parts = [names[m] for m in patches.material]
    owner = np.array([of_material[part] for part in parts])
    return owner, np.array([surfaces[k].emissivities[part] for k, part in zip(owner, parts)])
