"""The jet case: geometry, energy bookkeeping and the ci validation against Wu's self-similar solution."""

import numpy as np
import pytest

from sphbench.cases import get_case
from sphbench.evaluation.ladder import judge_order, ladder_orders
from sphbench.core.features import Features
from sphbench.run.runner import simulate


def test_particle_volume_matches_the_thesis_layout():
    """Fig. 3.5's lattice misses half a cell along the 45-degree diagonal: -0.2 % at Lx = 10 m, dx = 0.02 m."""
    case = get_case("jet")
    params = case.resolve({"Lx": 10.0, "Ly": 10.0, "dx": 0.02})
    count = int(case.build(params).particles.count)
    assert case.volume_error(params, count) == pytest.approx(-0.002, abs=1e-4)


def test_jet_scene_features():
    case = get_case("jet")
    f = Features.from_scene(case.build(case.resolve({})))
    assert not f.gravity and f.moving_walls and f.energy_budget and f.concave_corners
    assert not f.hydrostatic_correction and not f.viscosity


def test_paper_ladder_carries_the_thesis_table():
    """Table 3.1's three convergence series with their time steps, Fig. 3.7's four variants, Fig. 3.11's CFLs."""
    case = get_case("jet")
    rungs = case.ladder("paper")
    for rung in rungs:
        case.resolve(rung)
    at80 = [r for r in rungs if r["alpha"] == 80.0]
    assert [r["dt"] for r in at80] == [8e-5, 5e-5, 4e-5] and {r["c0"] for r in at80} == {800.0}
    variants = {(r["diffusion"], r["viscosity"]) for r in rungs if "diffusion" in r}
    assert variants == {("rusanov", 0.0), ("rusanov", 0.02), ("delta", 0.0), ("delta", 0.02)}
    assert sorted(r["cfl"] for r in rungs if "cfl" in r and "diffusion" not in r)[-1] > 1.5


@pytest.fixture(scope="module")
def ci_ladder():
    """The ci ladder at 45 degrees (6 m wedge, dx = 0.1, 0.075, 0.05 m): about 35 s on two cores."""
    case = get_case("jet")
    runs = []
    for rung in case.ladder("ci"):
        params = case.resolve(rung)
        result = simulate(case.build(params), case=case.name, parameters=params, progress=False)
        assert result.stable, result.diagnosis
        runs.append((params, result, {m.name: m for m in case.evaluate(result)}))
    return runs


@pytest.mark.validation
def test_jet_ci_wall_pressure_and_free_surface_against_wu(ci_ladder):
    """At dx = 0.05 m the barred metrics pass their derived bars (the peak's centroid within Wu's accuracy +
    the kernel's reach, the surface within 1.5 dx): measured centroid 0.065 root heights (bar 0.078),
    surface 0.037 S (0.075). The wall pressure's RMS and peak are reported per run (8.2 %, 12.6 %) and
    verified over the ladder."""
    params, result, metrics = ci_ladder[-1]
    for name in ("peak_position", "free_surface_distance"):
        assert metrics[name].passed, metrics[name]
    for name in ("wall_pressure_l2", "peak_pressure", "wall_pressure_max", "self_similarity", "energy_dissipation",
                 "energy_budget_residual"):
        assert metrics[name].passed is None
    assert metrics["peak_pressure"].reference == pytest.approx(1.95716, rel=1e-4)


@pytest.mark.validation
def test_jet_wall_pressure_converges_to_wu(ci_ladder):
    """SPH's wall pressure is first order in dx (kernel truncation at the wall): over the ci ladder its errors
    fall at every refinement, at orders inside the band 1 +- 0.81 (measured 0.97 RMS, 1.22 peak, 0.90
    surface), and the error extrapolated to dx -> 0 is judged against the a-priori allowance (Wu's accuracy +
    (u0/c0)^2): measured 0.053 +- 0.18 (RMS) and 0.082 +- 0.11 (peak) against 1.1e-3 and 7.1e-4, which the
    ladder fails: at c0 = 200 m/s its runs converge to a flow that keeps more than the allowance of Wu's."""
    summaries = [{"parameters": params, "metrics": [m.to_dict() for m in metrics.values()]}
                 for params, _, metrics in ci_ladder]
    orders = {c["metric"]: c for c in ladder_orders(get_case("jet"), summaries)}
    for name in ("wall_pressure_l2", "peak_pressure", "free_surface_distance"):
        entry = orders[name]
        assert entry["converging"], entry
        assert judge_order(entry["observed_order"], 1.0, entry["band"]) == "pass", entry
    for name in ("wall_pressure_l2", "peak_pressure"):
        entry, bar = orders[name], get_case("jet").spec(name).limit_bar(ci_ladder[0][0])
        assert entry["extrapolated_bar"] == bar and entry["extrapolated_error"] >= 0.0
        assert entry["limit_verdict"] == ("pass" if entry["extrapolated_error"] <= bar else "fail"), entry
        assert entry["verdict"] == entry["limit_verdict"], entry


@pytest.mark.validation
def test_jet_energy_budget_closes_without_viscosity(ci_ladder):
    """E(t) - E(0) equals the work of the walls, the diffusion and the reflections to the integration error
    (a solver check, not a published bar: the metric is reported; measured 1e-5 to 2e-5 of E(0))."""
    for _, _, metrics in ci_ladder:
        assert metrics["energy_budget_residual"].value < 1e-3, metrics["energy_budget_residual"]
        assert metrics["energy_dissipation"].value > 0  # Rusanov's flux only ever dissipates


def test_mean_wall_profile_averages_over_the_window_in_similarity_variables():
    """A wall profile that is exactly self-similar, plus an oscillation in time, averages back to itself."""
    from types import SimpleNamespace

    from sphbench.run.result import Series
    case = get_case("jet")
    params = case.resolve({})
    y = np.linspace(0.0, 3.0, 301)
    times = np.linspace(0.0, params["t_end"], 201)[1:]
    shape = lambda eta: np.exp(-eta ** 2)  # noqa: E731
    values = np.array([1000.0 * 25.0 * (shape(y / (5.0 * t)) + 0.3 * np.sin(2 * np.pi * t / 0.005))
                       for t in times])
    result = SimpleNamespace(parameters=params, scene={"probes": [{"name": "wall_pressure", "points": [[0.0, v] for v in y]}]},
                             probes={"wall_pressure": Series("wall_pressure", times, values)})
    eta = np.linspace(0.0, 2.0, 21)
    assert case.mean_wall_profile(result, eta) == pytest.approx(shape(eta), abs=0.02)


def test_a_domain_that_cannot_hold_the_similarity_region_is_refused():
    """At 80 degrees Wu's peak sits at 8.9 S, above the 6 m default wedge: the case refuses it (one line,
    naming the parameter and its allowed range) and takes the thesis's 50 m x 30 m domain; 60 and 70 degrees
    need more than 6 m too, 50 fits; the 3 m wedge is refused at 45; angles outside Wu's 3-85 deg are refused."""
    from sphbench.cases.base import CaseError
    case = get_case("jet")
    for overrides, name in (({"alpha": 80.0, "c0": 900.0}, "'Lx'"), ({"alpha": 70.0}, "'Lx'"),
                            ({"alpha": 80.0, "Lx": 50.0}, "'Ly'"), ({"Lx": 3.0, "Ly": 3.0}, "'Lx'"),
                            ({"alpha": 2.0}, "'alpha'"), ({"alpha": 86.0}, "'alpha'")):
        with pytest.raises(CaseError, match=name) as err:
            case.resolve(overrides)
        assert "\n" not in str(err.value) and ">=" in str(err.value)
    case.resolve({"alpha": 80.0, "Lx": 50.0, "Ly": 30.0, "c0": 800.0})
    case.resolve({"alpha": 50.0})


def test_peak_centroid_is_continuous_and_scale_free():
    """The peak's position: the centroid of the excess over 90 % of the maximum; a flat-topped profile with a
    small bump moves it a little, not to the bump (as the argmax would)."""
    from sphbench.cases.jet import peak_centroid
    eta = np.linspace(0.0, 3.0, 3001)
    flat = np.where(eta < 2.0, 1.0, 0.0)
    assert peak_centroid(eta, flat) == pytest.approx(1.0, abs=1e-3)
    bump = flat + 1e-3 * np.exp(-((eta - 1.8) / 0.05) ** 2)
    assert abs(peak_centroid(eta, bump) - 1.0) < 0.01
    assert peak_centroid(eta, 3.0 * bump) == pytest.approx(peak_centroid(eta, bump))
    assert np.isnan(peak_centroid(eta, 0.0 * eta))


@pytest.mark.parametrize("overrides", [{"dx": 0.05}, {"alpha": 50.0, "dx": 0.05}])
def test_wu_written_as_a_run_passes_and_the_nulls_fail_off_the_thesis_angles(overrides):
    """The scoring machinery at an angle off the thesis's list (50 degrees) as at 45: Wu's own profile and surface, written as the run's wall probe and final particles, pass every
    barred metric, and every null fails its targets."""
    from sphbench.evaluation.falsify import falsify
    rows = falsify(get_case("jet"), overrides)
    assert all(r["ok"] for r in rows), [r for r in rows if not r["ok"]]
    assert {r["metric"] for r in rows if r["expect"] == "pass"} == {"peak_position", "free_surface_distance"}


def _synthetic_ladder(profile_at):
    """The ci ladder's rungs written as runs whose wall probe reads ``profile_at(dx)`` (a function of y/S) and
    whose particles fill Wu's liquid, as summaries for ladder_orders."""
    case = get_case("jet")
    runs = []
    for rung in case.ladder("ci"):
        params = case.resolve(rung)
        wu = case.wu_solution(params)
        result = case._synthetic(params, profile_at(params["dx"], wu.wall_pressure), case._liquid(wu, params))
        runs.append({"parameters": params, "metrics": [m.to_dict() for m in case.evaluate(result)]})
    return {c["metric"]: c for c in ladder_orders(case, runs)}


def test_the_wall_pressure_is_verified_over_a_ladder_not_per_run():
    """Wu's profile off by a first-order error (1 + 2 dx/S) on the ci rungs falls at order 1 towards Wu's,
    within the a-priori allowance: verified. A profile whose error grows with refinement (1.3 - 2 dx/S: 10, 15,
    20 %) does not fall: not converging, a fail; a profile off by (dx/S)^3 converges too fast for the band: a
    fail."""
    first = _synthetic_ladder(lambda dx, cp: lambda e: cp(e) * (1.0 + 2.0 * dx))
    growing = _synthetic_ladder(lambda dx, cp: lambda e: cp(e) * (1.3 - 2.0 * dx))
    third = _synthetic_ladder(lambda dx, cp: lambda e: cp(e) * (1.0 + 200.0 * dx ** 3))
    for name in ("wall_pressure_l2", "peak_pressure"):
        assert first[name]["verdict"] == "pass" and first[name]["limit_verdict"] == "pass", first[name]
        assert first[name]["observed_order"] == pytest.approx(1.0, abs=0.05)
        assert growing[name]["verdict"] == "not converging", growing[name]
        assert third[name]["verdict"] == "fail" and "faster" in third[name]["note"], third[name]


def test_double_symmetric_layout_fills_the_45_degree_square_exactly():
    """Fig. 3.4: two squares of side n dx meet at their tips, no wall at all, velocities +-u0."""
    case = get_case("jet")
    # t_end 0.1 s: the 5.7 m rhombi hold the similarity region of S = 0.5 m, not of 1 m
    params = case.resolve({"layout": "double_symmetric", "Lx": 40 * np.sqrt(2) * 0.1, "dx": 0.1, "t_end": 0.1})
    scene = case.build(params)
    p = scene.particles
    assert p.count == 2 * 40 * 40 and scene.walls == []
    assert case.volume_error(params, p.count) == pytest.approx(0.0, abs=1e-12)
    assert np.array_equal(np.sign(p.u), -np.sign(p.x)) and np.all(np.abs(p.u) == params["u0"])
    other = case.resolve({"layout": "double_symmetric", "alpha": 60.0, "Lx": 4.0, "dx": 0.05, "t_end": 0.05})
    assert abs(case.volume_error(other, case.build(other).particles.count)) < 0.01


@pytest.mark.validation
def test_double_symmetric_jets_stay_mirror_symmetric():
    """Without walls the symmetry plane x = 0 is kept by the scheme alone: the two jets must stay mirror
    images of each other (to round-off growth) through the impact."""
    from scipy.spatial import cKDTree
    case = get_case("jet")
    params = case.resolve({"layout": "double_symmetric", "Lx": 20 * np.sqrt(2) * 0.2, "dx": 0.2, "t_end": 0.1})
    result = simulate(case.build(params), case=case.name, parameters=params, progress=False)
    assert result.stable, result.diagnosis
    fin = result.final_state
    pts = np.column_stack((fin["x"], fin["y"]))
    dist, _ = cKDTree(pts).query(np.column_stack((-fin["x"], fin["y"])))   # each particle's mirror image
    assert dist.max() < 1e-6 * params["dx"], dist.max()
    assert np.abs(fin["x"]).min() > 0.0   # no particle crossed the plane of symmetry
