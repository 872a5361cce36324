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


# ---------------------------------------------------------------------- dambreak2, Chen's variant with an open top
def test_chen_with_an_open_top_is_refused():
    case = get_case("dambreak2")
    with pytest.raises(CaseError, match=r"parameter 'top': interface = chen needs top = closed"):
        case.resolve({"dx": 0.06, "interface": "chen", "top": "open"})
    case.resolve({"dx": 0.06, "interface": "chen"})   # closed: accepted (stable at ci to t_end)


# the two blow-ups of an air particle at a wall's foot: dambreak2's right wall with an open top (t = 0.63 s), the
# two-phase beach's slope and wall, where the coarse lattice leaves the corner to the air (t = 3.2-3.8 s)
WALL_FEET = {"dambreak2": ({"dx": 0.06}, (3.22, 0.0)),
             "beach": ({"dx": 0.1, "depth": 0.7185, "model": "two_phase"}, (14.5, 0.7104))}


@pytest.mark.parametrize("case_name", sorted(WALL_FEET))
def test_chen_floor_leaves_an_expanded_air_particle_and_its_ghosts_without_pressure(case_name):
    """The cause: Chen's EOS floor at rho0 gives an air particle below its rest density, and every ghost the
    walls make of it, exactly zero pressure, so neither the air nor the wall resists its expansion (at
    dambreak2's right wall's foot at t = 0.63 s: 0.95 -> 0.69 rho0 in 40 steps; at the beach's, 1.04 -> 0.75
    rho0 in 8 steps after the air particle was sent back from the wall at 25 m/s); the thesis's model (no
    floor) pulls it back with the tension P0 ((rho/rho0)^1.4 - 1)."""
    case = get_case(case_name)
    overrides, foot = WALL_FEET[case_name]
    for interface in ("chen", "none"):
        # built past the beach's refusal of Chen's variant at this dx, to show what the refusal is for
        scene = case.build({**case.resolve({**overrides, "interface": "none"}), "interface": interface})
        p = scene.particles
        state = np.stack((p.x, p.y, p.u, p.v, p.rho)).astype(np.float64)
        corner = np.argmin(np.hypot(p.x - foot[0], p.y - foot[1]))   # the air particle in the wall's foot
        assert p.phase[corner] == AIR
        state[4, corner] = 0.8 * scene.phases[AIR].eos.rho0
        nbh = Solver(scene).neighbourhood(0.0, state)
        ghosts = np.flatnonzero((nbh.order >= nbh.n_fluid)
                                & (nbh.ghost_source[np.maximum(nbh.order - nbh.n_fluid, 0)] == corner))
        assert ghosts.size >= 3   # the floor's, the wall's and the corner's images
        pressure = nbh.p[np.append(ghosts, nbh.rank[corner])]
        if interface == "chen":
            assert np.all(pressure == 0.0)
        else:
            p0 = scene.phases[AIR].background_pressure
            assert np.all(pressure < -0.2 * p0)


# ---------------------------------------------------------------------- the two-phase beach, Chen's variant
def test_chen_on_the_two_phase_beach_is_refused_where_the_wall_foot_is_dry():
    """Six round-off twins at dx = 0.1 m tore below 0.7 rho0 at the wall's foot (t = 3.21-3.72 s), where the
    still water, 8 mm deep at the wall, is left to the air by a lattice half a spacing clear of the slope."""
    from sphbench.cases.beach import wall_foot_gap
    case = get_case("beach")
    two_phase = {"depth": 0.7185, "model": "two_phase"}
    assert wall_foot_gap({"dx": 0.1, "depth": 0.7185}) == pytest.approx(1.65)
    with pytest.raises(CaseError, match=r"parameter 'dx': interface = chen on the two-phase beach needs water at "
                                        r"the wall's foot.* 1\.65 m from the wall"):
        case.resolve({"dx": 0.1, **two_phase, "interface": "chen"})
    case.resolve({"dx": 0.1, **two_phase, "interface": "none"})            # the thesis's model: accepted
    case.resolve({"dx": 0.1, "interface": "chen"})                          # single phase: no air to tear
    for dx in (0.005, 0.004, 0.003):   # the thesis's two-phase spacings put water within a spacing of the wall
        assert wall_foot_gap({"dx": dx, "depth": 0.7185}) <= dx
