"""The dam break with air (dambreak2): its ci run scored against Zhou, and the gauges and metrics it shares with
the single-phase dam break. (Its own file: the run is one of the suite's longest, and pytest-xdist hands out
whole files.)"""

import math

import pytest

from sphbench.cases import get_case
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
    # Zhou's records against the experiment's own uncertainty: scored (pass or fail is the result), finite
    for name in ("H1_error", "H2_error", "P2_error", "front_error", "energy_gain"):
        assert metrics[name].verdict in ("pass", "fail") and math.isfinite(metrics[name].error), metrics[name]
    for name in ("H1_top_error", "H2_top_error", "clock_shift", "energy_loss"):
        assert metrics[name].verdict == "reported", metrics[name]
    assert metrics["energy_gain"].passed, metrics["energy_gain"]
    assert metrics["front_error"].passed, metrics["front_error"]
    energy = result.diagnostics["energy"].column("total")
    assert energy[-1] < energy[0]               # the scheme dissipates, it never feeds the flow


def test_dambreak2_takes_its_gauges_and_zhou_metrics_from_dambreak():
    single, double = get_case("dambreak"), get_case("dambreak2")
    assert double.metrics[:len(single.metrics)] == single.metrics
    assert double.parameter("t_end").default == single.parameter("t_end").default
    probes = lambda case: [p.describe() for p in case.build(case.resolve({"dx": 0.1})).probes]
    assert probes(double) == probes(single)
