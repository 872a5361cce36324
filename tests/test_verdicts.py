"""Declared metrics, three-valued verdicts and judged convergence orders, on a small constructed case."""

import math

import numpy as np
import pytest

from sphbench.cases.base import Case, MetricDeclarationError, MetricSpec, Parameter
from sphbench.evaluation.falsify import NullPrediction, coverage, falsify, synthetic_result, time_series_nulls
from sphbench.evaluation.ladder import judge_order, ladder_orders
from sphbench.run.result import Series


class _Toy(Case):
    """A probe 'h' scored against h_ref(t) = sin(t) on [0, 3]; 'spread' reported. It builds no scene and
    declares no inputs (Case's abstract methods): only its scoring is tested."""

    def build(self, params):
        raise NotImplementedError("a toy case builds no scene")

    def inputs(self, params):
        return ()

    def score(self, result):
        params = result.parameters
        s = result.probes["h"]
        err = float(np.sqrt(np.mean((s.values - np.sin(s.time)) ** 2)))
        return [self.metric("h_error", params, err, 0.0, err),
                self.metric("spread", params, float(np.std(s.values)), None, 0.0)]

    def null_predictions(self, params):
        t = np.linspace(0.0, 3.0, 301)
        return [NullPrediction(label, synthetic_result(self, params, probes={"h": Series("h", t, v)}), ("h_error",))
                for label, v in time_series_nulls(t, np.sin(t), arrival=0.0, delay=1.5).items()]

    def reference_prediction(self, params):
        t = np.linspace(0.0, 3.0, 301)
        return NullPrediction("reference", synthetic_result(self, params, probes={"h": Series("h", t, np.sin(t))}),
                              ("h_error",), expect="pass")


TOY = _Toy(name="toy", parameters=(Parameter("dx", 0.1, "m", "spacing", low=0.0),),
           metrics=(MetricSpec("h_error", "", "RMS error", tolerance=0.1, source="a derivation for the test",
                               expected_order=1.0, order_source="first-order scheme"),
                    MetricSpec("spread", "", "spread", tolerance=None, source="no reference for the spread",
                               order_source="no order expected: a value without a reference")))


def test_declared_metrics_carry_their_bar_and_source():
    res = TOY.reference_prediction(TOY.resolve()).result
    m = {m.name: m for m in TOY.evaluate(res)}
    assert m["h_error"].verdict == "pass" and m["h_error"].tolerance == 0.1
    assert m["h_error"].source == "a derivation for the test"
    assert m["spread"].verdict == "reported" and m["spread"].passed is None


def test_evaluate_refuses_undeclared_missing_or_hand_barred_metrics():
    from sphbench.evaluation.scoring import Metric
    res = TOY.reference_prediction(TOY.resolve()).result

    class Missing(_Toy):
        def score(self, result):
            return super().score(result)[:1]

    class HandBarred(_Toy):
        def score(self, result):
            first, second = super().score(result)
            return [Metric("h_error", first.value, 0.0, first.error, 0.5), second]   # bar not from its spec

    for cls in (Missing, HandBarred):
        case = cls(name="toy", parameters=TOY.parameters, metrics=TOY.metrics)
        with pytest.raises(MetricDeclarationError):
            case.evaluate(res)
    with pytest.raises(MetricDeclarationError, match="declares no metric 'typo'"):
        TOY.metric("typo", {}, 1.0, 0.0, 0.0)
    skipped = TOY.not_scored("h_error", "the run ends before the window")
    assert skipped.verdict == "reported" and skipped.description.startswith("not scored")


def test_falsify_fails_every_null_and_passes_the_reference():
    rows = falsify(TOY)
    assert all(r["ok"] for r in rows), rows
    assert {r["prediction"] for r in rows if r["expect"] == "fail"} == {
        "zero", "flat at the mean", "delayed 1.5 s", "scaled 0.5", "scaled 2"}
    assert coverage(TOY, rows, TOY.resolve()) == {"h_error": 5}   # the reported metric needs none


def test_a_bar_that_passes_everything_is_caught_by_falsify():
    loose = _Toy(name="toy", parameters=TOY.parameters,
                 metrics=(MetricSpec("h_error", "", "", tolerance=10.0, source="too loose"), TOY.metrics[1]))
    assert not all(r["ok"] for r in falsify(loose))


def test_judge_order_band_is_two_sided():
    assert judge_order(0.6, 1.0, 0.5) == "pass"
    assert judge_order(0.4, 1.0, 0.5) == "fail"
    assert judge_order(1.6, 1.0, 0.5) == "fail"              # faster than the band allows fails too
    assert judge_order(None, 1.0, 0.5) == "not converging"   # the errors do not fall: no order observed
    assert judge_order(math.nan, 1.0, 0.5) == "not converging"
    assert judge_order(0.4, None, 0.5) == "reported"         # no order expected


def test_ladder_orders_are_judged_per_series():
    runs = []
    for series, power in ((0.5, 1.2), (1.0, 0.3)):
        for dx in (0.04, 0.02, 0.01):
            runs.append({"parameters": {"dx": dx, "cfl": series}, "metrics": [
                {"name": "h_error", "value": 1.0, "reference": 0.0, "error": 3.0 * dx ** power},
                {"name": "spread", "value": 1.0, "reference": None, "error": 0.0}]})
    runs.append({"parameters": {"dx": 0.02, "cfl": 2.0}, "metrics": [   # a single-rung series: no order
        {"name": "h_error", "value": 1.0, "reference": 0.0, "error": 0.1}]})
    orders = {c["series"]["cfl"]: c for c in ladder_orders(TOY, runs) if c["metric"] == "h_error"}
    assert set(orders) == {0.5, 1.0}
    assert orders[0.5]["observed_order"] == pytest.approx(1.2) and orders[0.5]["passed"] is True
    assert orders[1.0]["observed_order"] == pytest.approx(0.3) and orders[1.0]["passed"] is False
    # three rungs at ratio 2: the band is 2 s / (sqrt(2) ln 2) with s = 0.2
    assert orders[1.0]["band"] == pytest.approx(0.4 / (math.sqrt(2) * math.log(2)))
    assert orders[1.0]["verdict"] == "fail" and orders[1.0]["order_source"] == "first-order scheme"


def test_a_metric_without_a_reference_gets_the_order_of_its_values():
    runs = [{"parameters": {"dx": dx}, "metrics": [
        {"name": "h_error", "value": 1.0, "reference": 0.0, "error": 3.0 * dx},
        {"name": "spread", "value": 1000.0 + 50.0 * dx, "reference": None, "error": 0.0}]}
        for dx in (0.04, 0.02, 0.01)]
    orders = {c["metric"]: c for c in ladder_orders(TOY, runs)}
    assert orders["h_error"]["observed_order"] == pytest.approx(1.0) and orders["h_error"]["passed"]
    assert orders["spread"]["observed_order"] == pytest.approx(1.0)      # Richardson on the values
    assert orders["spread"]["extrapolated"] == pytest.approx(1000.0)
    assert orders["spread"]["passed"] is None and orders["spread"]["expected_order"] is None
