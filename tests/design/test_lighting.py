"""Inverse lighting design on the room: constraints met, gradients cheaper, infeasible named."""
import numpy as np
import pytest

import prosim
from prosim.design import float64
from prosim.design.lighting import (DesignError, LightingModel, Variable, mean_over, optimise,
                                    part)


@pytest.fixture(scope="module")
def room():
    patches = prosim.make_patches(prosim.load_scene("room"))
    F = prosim.form_factors(patches, "hemicube", resolution=16)
    desk = part(patches, "wood", facing=(0, 0, 1), within=((2.0, 1.0, 0.7), (4.0, 2.6, 0.8)))
    variables = [
        Variable("luminaires", "emission", part(patches, "luminaire"), 0.05, 5.0),
        Variable("bulb", "emission", part(patches, "bulb"), 0.05, 5.0),
        Variable("walls", "reflectance", part(patches, "walls"), 0.5, 1.2),
        Variable("ceiling", "reflectance", part(patches, "ceiling"), 0.5, 1.15),
    ]
    return LightingModel(patches, F, variables), desk


def desk_lux(desk):
    return lambda model, x: mean_over(model.illuminance(x), model.patches.areas, desk)


def flux(model, x):
    return model.flux(x)


def test_the_desk_is_a_part_of_the_table_top(room):
    model, desk = room
    p = model.patches
    assert np.allclose(p.centroids[desk, 2], 0.75) and np.allclose(p.normals[desk], (0, 0, 1))
    with pytest.raises(DesignError, match="no material 'glass'.*walls"):
        part(p, "glass")


def test_a_target_on_the_desk_is_met_with_less_light_and_gradients_cost_fewer_evaluations(room):
    model, desk = room
    lux = desk_lux(desk)
    with float64():
        at_start = float(lux(model, model.start))
    target = 1.5 * at_start
    constraints = {"desk lux": lambda m, x: lux(m, x) / target - 1}
    outcomes = {a: optimise(model, lambda m, x: flux(m, x) / 1e4, constraints, a, tol=1e-4)
                for a in ("SLSQP", "CCSAQ", "COBYLA")}
    with float64():
        for outcome in outcomes.values():
            reached = float(lux(model, outcome.x))
            assert reached >= target * (1 - outcome.feasibility), outcome
            # the reflectances go up first: light bounced costs no lumens
            assert outcome.x[2] == pytest.approx(1.2, abs=1e-3) and outcome.x[3] == pytest.approx(1.15, abs=1e-3)
    cobyla = outcomes["COBYLA"]
    for name in ("SLSQP", "CCSAQ"):
        gradient = outcomes[name]
        assert gradient.objective == pytest.approx(cobyla.objective, rel=1e-3), name
        assert gradient.evaluations < cobyla.evaluations / 3, (name, gradient.evaluations,
                                                               cobyla.evaluations)


def test_an_infeasible_target_is_a_clear_error(room):
    model, desk = room
    lux = desk_lux(desk)
    with float64():
        most = float(lux(model, model.bounds[1]))
    with pytest.raises(DesignError, match="'desk lux' falls short"):
        optimise(model, flux, {"desk lux": lambda m, x: lux(m, x) / (10 * most) - 1}, "SLSQP")


def test_the_smooth_uniformity_never_exceeds_the_true_one_and_stays_close():
    from prosim.design.lighting import SOFTNESS, uniformity

    rng = np.random.default_rng(5)
    for _ in range(20):
        values, areas = rng.uniform(100, 500, 50), rng.uniform(0.1, 1.0, 50)
        where = np.flatnonzero(rng.random(50) < 0.5)
        with float64():
            smooth = float(uniformity(values, areas, where))
        true = values[where].min() / (areas[where] @ values[where] / areas[where].sum())
        assert true - SOFTNESS * np.log(len(where)) <= smooth <= true + 1e-12   # rounding
