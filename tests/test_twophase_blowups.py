"""The two-phase blow-ups of issue 30 (docs/results/twophase_blowups.md): each cause measured at ci cost, and
the configuration refused in advance where the blow-up is the model's limit."""

import numpy as np
import pytest

from sphbench.cases import CaseError, get_case
from sphbench.cases.twophase import AIR
from sphbench.core.solver import Solver


def _rates_at_rest(overrides):
    case = get_case("dambreak2")
    scene = case.build(case.resolve({"dx": 0.06, **overrides}))
    p = scene.particles
    rates, _ = Solver(scene).derivatives(0.0, np.stack((p.x, p.y, p.u, p.v, p.rho)).astype(np.float64))
    return p, rates


# ------------------------------------------------------------------ dambreak2, cohesion with an open top
def test_cohesion_with_an_open_top_is_refused():
    case = get_case("dambreak2")
    with pytest.raises(CaseError, match=r"parameter 'top': interface = cohesion needs top = closed"):
        case.resolve({"dx": 0.06, "interface": "cohesion", "top": "open"})
    case.resolve({"dx": 0.06, "interface": "cohesion"})            # the thesis's closed tank: accepted
    case.resolve({"dx": 0.06, "interface": "none", "top": "open"})  # an open top without cohesion: accepted


def test_cohesive_air_is_pushed_off_the_water_at_rest():
    """The cause: at rest the pair sums see the cohesive air's Tait pressure, a rho_air^2 = cohesion P0 above
    the water's at their interface; nothing but a lid balances it. The air layer over the column (y = 0.63 m,
    x < 1.1 m: flat interface, hydrostatic state) accelerates upwards at about 5.8e4 m/s^2, the air as a whole
    is pushed up by about 5.9e3 N/m, over a hundred times its weight. Without cohesion what is left is the
    lattice's discrete hydrostatic jump (the water's top row half a spacing deep, rho_w g dx / 2 = 290 Pa on an
    air of 1 kg/m^3): 3.0e3 m/s^2 on the layer and a lift of 7.7 weights, which the flow absorbs."""
    results = {}
    for interface in ("none", "cohesion"):
        p, rates = _rates_at_rest({"interface": interface})
        air = p.phase == AIR
        layer = air & np.isclose(p.y, 0.63) & (p.x < 1.1)
        assert layer.sum() == 18
        weight = 9.81 * p.mass[air].sum()
        results[interface] = (rates[3][layer].mean(), (p.mass * rates[3])[air].sum() / weight)
    layer_none, lift_none = results["none"]
    layer_cohesion, lift_cohesion = results["cohesion"]
    assert 2.0e3 < layer_none < 4.0e3
    assert 5.0e4 < layer_cohesion < 7.0e4
    assert lift_cohesion > 100 and lift_cohesion > 10 * lift_none
