"""The dam break with air (dambreak2): its ci run scored against Zhou, and the gauges and metrics it shares with
the single-phase dam break. (Its own file: the run is one of the suite's longest, and pytest-xdist hands out
whole files.)"""

import pytest

from sphbench.cases import get_case
from sphbench.evaluation.skill import skill_table
from sphbench.run.runner import simulate


@pytest.mark.validation
@pytest.mark.data
def test_dambreak2_ci_validation():
    case = get_case("dambreak2")
    # to 1.25 s, not the 2.1 s of Zhou's full windows: each record is scored over the part of its window the
    # run covers (at least dambreak.MIN_WINDOW, 0.5 s, for P2, the last to be reached), at 60 % of the cost
    params = case.resolve({"dx": 0.06, "t_end": 1.25})
    result = simulate(case.build(params), case=case.name, parameters=params, progress=False)
    assert result.stable, result.diagnosis
    metrics = {m.name: m for m in case.evaluate(result)}
    # the water comes on time and in the right amount: the heights rank above the zero, the record delayed by
    # the free-fall time and the record scaled by 0.5 or 2, scored the same way over the same shortened
    # windows. (Not asked: over those windows, the thin layer before the reflected bore comes back, a flat
    # line at the record's mean is within 0.02 H of it, which no null-beating margin can be read from.)
    table = skill_table(case, {"dx": 0.06, "t_end": 1.25})
    moving = [c.label for c in table.of("null") if c.label.startswith(("zero", "delayed", "scaled"))]
    assert len(moving) == 4
    for name in ("H1_envelope_error", "H2_envelope_error"):
        for null in moving:
            assert metrics[name].error < table.errors[(null, name)], (name, null)
    # and the impact with it, on time within the records' relative timing
    assert metrics["P2_peak_time"].passed, metrics["P2_peak_time"]
    for name in ("H1_top_error", "H2_top_error", "clock_shift", "energy_loss", "H1_error", "H2_error", "P2_error"):
        assert metrics[name].verdict == "reported", metrics[name]
    # the plateau's window ends after 1.25 s: not scored
    assert metrics["P2_plateau"].description.startswith("not scored")
    assert metrics["energy_gain"].passed, metrics["energy_gain"]
    assert metrics["front_error"].passed, metrics["front_error"]
    energy = result.diagnostics["energy"].column("total")
    assert energy[-1] < energy[0]               # the scheme dissipates, it never feeds the flow


@pytest.mark.data
def test_dambreak2_skill_table_holds_the_claim():
    """dambreak2 scores Zhou's records with dambreak's pieces: at its default duration (the full windows) an
    independent prediction beats every null and the climatology on each barred metric of those records."""
    table = skill_table(get_case("dambreak2"))
    assert table.violations() == []
    assert table.untested == ["energy_gain"]   # a conservation check: no measured record


def test_dambreak2_takes_its_gauges_and_zhou_metrics_from_dambreak():
    single, double = get_case("dambreak"), get_case("dambreak2")
    assert double.metrics[:len(single.metrics)] == single.metrics
    assert double.parameter("t_end").default == single.parameter("t_end").default
    probes = lambda case: [p.describe() for p in case.build(case.resolve({"dx": 0.1})).probes]
    assert probes(double) == probes(single)
