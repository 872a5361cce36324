"""The two-phase cases hydrostatic2 and bubble: set-up, scoring helpers and ci validation runs (dambreak2:
test_dambreak2.py)."""

import math

import numpy as np
import pytest

from references.hydrostatic import HydrostaticStack
from sphbench.cases import CaseError, get_case
from sphbench.cases.bubble import _mirror_distance, bubble_particles
from sphbench.cases.twophase import AIR, WATER
from sphbench.run.runner import simulate


def _run(case, overrides):
    params = case.resolve(overrides)
    result = simulate(case.build(params), case=case.name, parameters=params, progress=False)
    assert result.stable, result.diagnosis
    return result, {m.name: m for m in case.evaluate(result)}


# ----------------------------------------------------------------------------------------------- set-up
def test_hydrostatic2_starts_at_the_exact_two_layer_state():
    case = get_case("hydrostatic2")
    params = case.resolve({"dx": 0.1})
    scene = case.build(params)
    p = scene.particles
    assert p.count == 200 and (p.phase == AIR).sum() == 100
    water, air = scene.phases
    # equal background pressures, c_w = 30 m/s -> c_air = 373.5 m/s; dt from c_air
    assert water.background_pressure == pytest.approx(air.background_pressure)
    assert air.eos.c0 == pytest.approx(373.54, abs=0.01)
    assert scene.time_step() == pytest.approx(params["cfl"] * scene.eps / air.eos.c0)
    ref = case.reference_for(params)
    assert isinstance(ref, HydrostaticStack)
    np.testing.assert_allclose(p.rho, ref.density(p.y), rtol=1e-12)
    # -rho_air g H_air L, up to the air's compressibility (1e-5)
    assert case.exact_force(params) == pytest.approx(-1.29 * 9.81, rel=1e-4)


def test_two_phase_parameters_are_checked():
    with pytest.raises(CaseError, match="'dx' must divide"):
        get_case("hydrostatic2").resolve({"dx": 0.3})
    with pytest.raises(CaseError, match="interface"):
        get_case("hydrostatic2").resolve({"interface": "cohesion"})
    with pytest.raises(CaseError, match="radius"):
        get_case("bubble").resolve({"dx": 0.3})
    with pytest.raises(CaseError, match="interface"):
        get_case("dambreak2").resolve({"interface": "level-set"})


def test_chen_variant_switches_the_scheme():
    case = get_case("dambreak2")
    scheme = case.build(case.resolve({"dx": 0.1, "interface": "chen"})).scheme
    assert scheme.pressure_gradient == "plain" and scheme.density_reinit_every == 20
    assert scheme.viscosity == 0.02 and scheme.diffusion == "none" and scheme.density_floor == 1.0
    plain = case.build(case.resolve({"dx": 0.1})).scheme
    assert plain.pressure_gradient == "symmetric" and plain.density_reinit_every == 0


def test_open_and_closed_tops():
    case = get_case("dambreak2")
    closed = case.build(case.resolve({"dx": 0.1}))
    opened = case.build(case.resolve({"dx": 0.1, "top": "open"}))
    assert "top" in {w.name for w in closed.walls} and "top" not in {w.name for w in opened.walls}


def test_bubble_set_up_is_symmetric_and_at_hydrostatic_density():
    case = get_case("bubble")
    params = case.resolve({"dx": 0.1})
    scene = case.build(params)
    p = scene.particles
    air = p.phase == AIR
    # lattice area of the disc, pi R^2 / dx^2 = 314 particles
    assert abs(air.sum() - math.pi / 0.01) < 10
    assert np.mean(p.x[air]) == pytest.approx(3.0, abs=1e-12)
    assert _mirror_distance(p.x[air], p.y[air], 3.0) == pytest.approx(0.0, abs=1e-12)
    water_eos, air_eos = (ph.eos for ph in scene.phases)
    assert air_eos.rho0 == pytest.approx(1.0, abs=1e-3)   # equal P0 with Grenier et al.'s sound speeds
    pressure = 1000.0 * 9.81 * (10.0 - p.y)
    np.testing.assert_allclose(water_eos.pressure(p.rho[~air]), pressure[~air], rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(air_eos.pressure(p.rho[air]), pressure[air], rtol=1e-9, atol=1e-6)


def test_bubble_detection_keeps_large_lobes_and_drops_strays():
    dx = 0.1
    gx, gy = np.meshgrid(np.arange(10) * dx, np.arange(10) * dx)
    lobe_a = np.column_stack((gx.ravel(), gy.ravel()))
    lobe_b = lobe_a + [3.0, 0.0]                        # a second lobe far away: bubble too
    strays = np.array([[1.5, 2.0], [2.0, 2.5]])          # isolated particles: outside
    pts = np.vstack((lobe_a, lobe_b, strays))
    water = np.array([[5.0, 5.0]])
    x = np.concatenate((pts[:, 0], water[:, 0]))
    y = np.concatenate((pts[:, 1], water[:, 1]))
    phase = np.concatenate((np.full(len(pts), AIR), [WATER]))
    inside = bubble_particles(x, y, phase, dx)
    assert inside.size == 200 and set(inside) == set(range(200))


def test_adiabatic_area_ratio_follows_the_air_eos():
    case = get_case("bubble")
    params = case.resolve({})
    # rising from y = 2 to 5 (R = 1): the pressure drops by 3 rho_w g, the air expands by the EOS's ratio
    _, air = case.phases(params)
    expected = air.eos.density(1000 * 9.81 * 8.0) / air.eos.density(1000 * 9.81 * 5.0)
    assert case.adiabatic_area_ratio(params, 2.0, 5.0) == pytest.approx(expected, rel=1e-12)
    assert expected > 1.0
    assert case.potential_flow_acceleration(params) == pytest.approx(9.81 * (1000 - 1) / 1001, rel=1e-3)


def test_bubble_rise_is_reported_and_a_sinking_bubble_fails_the_start():
    """The rise has no reference past the start: reported, never passed; the start is barred against the
    potential-flow a0, which a bubble that sinks (or stays put) fails."""
    case = get_case("bubble")
    for interface in ("none", "cohesion"):
        params = case.resolve({"dx": 0.2, "interface": interface})
        a0 = case.potential_flow_acceleration(params)
        sinking = {m.name: m for m in case.evaluate(case._synthetic(params, accel=-a0))}
        assert sinking["rise"].verdict == "reported" and sinking["rise"].value < 0
        assert sinking["start_acceleration"].verdict == "fail"
        start = {m.name: m for m in case.evaluate(case._synthetic(params))}
        assert start["start_acceleration"].verdict == "pass" and start["rise"].passed is None
        barred = {m.name for m in start.values() if m.barred}
        extra = {"area_error", "outside_fraction"} if interface == "cohesion" else set()
        assert barred == {"start_acceleration", "centroid_offset"} | extra


def test_hydrostatic2_air_is_barred_on_its_own_scale():
    """The air's error in water units is reported (its whole range is 0.0013 rho_w g H_w); on its own scale it
    is barred by the consistency bound, which an air at the interface pressure throughout fails."""
    case = get_case("hydrostatic2")
    params = case.resolve({"dx": 0.05})
    assert case.spec("air_pressure_error").bar(params) is None
    eps = 1.33 * 0.05
    assert case.spec("air_pressure_error_own_scale").bar(params) == pytest.approx(eps * math.sqrt(3 * eps))
    flat = [n for n in case.null_predictions(params) if n.label.startswith("air flat")][0]
    own = {m.name: m for m in case.evaluate(flat.result)}["air_pressure_error_own_scale"]
    assert own.verdict == "fail" and own.error == pytest.approx(1 / math.sqrt(3), rel=0.02)


# ------------------------------------------------------------------------------------------ validation
@pytest.mark.validation
def test_hydrostatic2_ci_validation():
    case = get_case("hydrostatic2")
    result, metrics = _run(case, {"dx": 0.05})
    for name in ("interface_force_error", "water_pressure_error"):
        assert metrics[name].passed, metrics[name]
    # the air's own-scale pressure and the interface speed are barred and, with the air bouncing on the sigma = 1
    # form's cushion, fail at ci (a model result, see sphbench.cases.hydrostatic2): not asserted either way
    assert metrics["air_pressure_error_own_scale"].barred and metrics["interface_speed"].barred
    assert metrics["air_pressure_error"].verdict == "reported"
    force = metrics["interface_force_error"]
    assert force.reference == pytest.approx(-12.655, abs=1e-3)
    # no air particle escaped through the open top and none sank into the water
    fin = result.final_state
    assert fin["y"][fin["phase"] == AIR].min() > fin["y"][fin["phase"] == WATER].max()


@pytest.fixture(scope="module")
def bubble_runs():
    case = get_case("bubble")
    return {interface: _run(case, {"dx": 0.2, "interface": interface}) for interface in ("none", "cohesion")}


@pytest.mark.validation
@pytest.mark.parametrize("interface", ["none", "cohesion"])
def test_bubble_ci_validation(bubble_runs, interface):
    result, metrics = bubble_runs[interface]
    barred = {name for name, m in metrics.items() if m.barred}
    assert barred == {"start_acceleration", "centroid_offset"} | (
        {"area_error", "outside_fraction"} if interface == "cohesion" else set())
    for name in barred:
        if metrics[name].chaotic:   # one run of it is a coin toss (the centroid without cohesion: 1 twin of 6 fails)
            assert metrics[name].verdict == "indeterminate", metrics[name]
        else:
            assert metrics[name].passed, metrics[name]
    assert metrics["centroid_offset"].chaotic == (interface != "cohesion")
    centroid = result.probes["bubble"].column("centroid_y")
    assert metrics["rise"].verdict == "reported"
    assert metrics["rise"].value > 1.0          # over a radius in t sqrt(g/R) = 3.1
    # rising throughout, sampled every 0.2 sqrt(R/g) (outputs come every 0.02; the start rings acoustically)
    assert np.all(np.diff(centroid[::10]) > 0.0)
    mass = result.final_state["mass"]
    assert mass.sum() == pytest.approx(get_case("bubble").build(result.parameters).particles.mass.sum())


@pytest.mark.validation
def test_cohesion_keeps_the_air_together(bubble_runs):
    none = bubble_runs["none"][1]["outside_fraction"].value
    cohesion = bubble_runs["cohesion"][1]["outside_fraction"].value
    assert cohesion <= none
