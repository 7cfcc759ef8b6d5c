"""Hierarchical radiosity through sheets (issue 26): ``hollow_pyramid``'s frosted glass,
whose two sides each send on what the other gathers (equation (4) of the original paper),
and a lamp that only the glass can see, hidden inside the pyramid's cluster."""
import dataclasses

import numpy as np
import pytest

import prosim
from prosim.errors import SolverError
from prosim.hierarchical import solve
from prosim.patches import make_patches
from prosim.scene.loader import load_scene


@pytest.fixture(scope="module")
def pyramid():
    return make_patches(load_scene("hollow_pyramid"), max_edge=0.75)


def balance(result):
    """(3,) absorbed over emitted power, less 1: sum A (1 - rho - tau) H against sum A E."""
    s = result.solution
    p, areas = s.patches, s.areas[:, None]
    absorbed = (areas * (1 - p.reflectance - p.transmittance) * s.irradiance).sum(axis=0)
    return absorbed / (areas * p.emission).sum(axis=0) - 1


@pytest.fixture(scope="module")
def solved(pyramid):
    return solve(pyramid, eps=1e-2)


def test_the_glass_transmits_as_direct_on_nishita(pyramid, solved):
    """Against ``direct`` on ``nishita`` factors: the glass's mean within 1.5 % (measured
    0.6 %), and the room's surfaces outside the pyramid, lit only through the glass (dark
    without transmission), within 1 % in the mean (measured 0.13 %) and each within 3 % of
    the brightest of them (measured 1.6 %). The floor inside the pyramid's base is left
    out: its patches run under the lamp tile, and ``nishita`` sees them from their centres
    (uncovered), the links by rays over their whole area (partly covered), so they differ
    there by the contact shadow, not by the transmission."""
    reference = prosim.solve(pyramid, prosim.form_factors(pyramid, "nishita"),
                             "direct").radiosity
    names = np.array([pyramid.materials[m].name for m in pyramid.material])
    c = pyramid.centroids
    base = (np.abs(c[:, 0]) < 0.55) & (np.abs(c[:, 1]) < 0.55) & (c[:, 2] < 0.02)
    glass, outside = names == "frosted glass", (names == "walls") & ~base
    got = solved.patch_radiosity
    assert np.all(pyramid.twin[glass] >= 0)
    for part, mean, worst in ((glass, 1.5e-2, None), (outside, 1e-2, 3e-2)):
        gap = got[part] - reference[part]
        assert np.abs(gap.mean(axis=0) / reference[part].mean(axis=0)).max() < mean
        if worst:
            assert (np.abs(gap).max(axis=0) / reference[part].max(axis=0)).max() < worst


def test_energy_balance_through_the_glass(solved):
    """Emitted = absorbed, the glass absorbing 1 - rho - tau of what it gathers: within 1 %
    (measured 0.3 %)."""
    assert np.abs(balance(solved)).max() < 1e-2


def test_each_side_of_a_sheet_sends_on_what_its_twin_gathers(solved):
    """B = E + rho H + tau H_twin on both sides of every glass leaf, to the sweeps' tol."""
    s = solved.solution
    p = s.patches
    side = np.flatnonzero(p.twin >= 0)
    assert len(side) and np.array_equal(p.twin[p.twin[side]], side)
    want = p.emission + p.reflectance * s.irradiance
    want[side] += p.transmittance[side] * s.irradiance[p.twin[side]]
    assert np.allclose(s.radiosity, want, rtol=1e-4, atol=1e-6 * s.radiosity.max())
    inside = np.flatnonzero(p.twin >= 0)
    assert np.any(s.irradiance[inside] > 2 * s.irradiance[p.twin[inside]])   # sides differ


def test_a_lamp_its_cluster_hides_does_not_shine_out(pyramid):
    """The pyramid made opaque, no refinement (eps 1: the coarsest links, clusters from the
    ceiling to the pyramid and its lamp together): the lamp is hidden from the room by its
    own cluster's glass, and each member's own shadow rays keep its light in: absorbed
    within 1 % of emitted (22 % more with one visibility per cluster link)."""
    opaque = tuple(dataclasses.replace(m, transmittance=(0.0, 0.0, 0.0))
                   for m in pyramid.materials)
    result = solve(dataclasses.replace(pyramid, materials=opaque), eps=1.0)
    assert result.figures["cluster_links"] > 0
    assert np.abs(balance(result)).max() < 1e-2


def test_solid_transmitting_walls_are_refused_by_name():
    p = make_patches(load_scene("hollow_pyramid", wall=0.05), max_edge=1.0)
    with pytest.raises(SolverError, match="frosted glass.*solid walls.*Sheet"):
        solve(p)
