"""Skill tables (sphbench.evaluation.skill) and the record features they rank (evaluation.record_features): the
claim holds for the dam break and fails where an independent prediction is no better than a null; the
envelope forgives a timing error up to tau and no more; the impact's features read what a sensor's user reads;
describe and the report print the table."""

import math

import numpy as np
import pytest

from sphbench.cases import get_case
from sphbench.cli import main
from sphbench.evaluation.falsify import CLIMATOLOGY, NullPrediction
from sphbench.evaluation.record_features import envelope_errors, impact_features
from sphbench.evaluation.skill import SKILL_HEADING, skill_lines, skill_table


# ------------------------------------------------------------------------------------------- features
def test_the_envelope_forgives_a_timing_error_up_to_tau_and_no_more():
    t = np.linspace(0.0, 2.0, 2001)
    ref = np.exp(-((t - 1.0) / 0.05) ** 2)   # a peak 0.05 s wide
    score = lambda shift_of_peak, tau: envelope_errors(t, np.exp(-((t - 1.0 - shift_of_peak) / 0.05) ** 2), t, ref,
                                                       (0.5, 1.5), 0.0, tau)
    assert score(0.0, 0.0) == pytest.approx(0.0, abs=1e-9)
    assert score(0.012, 0.013) == pytest.approx(0.0, abs=1e-6)   # inside the tolerance: nothing to pay
    assert score(0.012, 0.0) > 0.05                               # the plain distance pays for it
    late = score(0.25, 0.013)
    assert late > 0.8 * score(0.25, 0.0) > 0.1                   # far outside it: most of the difference
    # a prediction that does not cover the window is not scored
    assert math.isnan(envelope_errors(t[:1], ref[:1], t, ref, (0.5, 1.5), 0.0, 0.013))


def test_impact_features_read_the_peak_its_time_the_impulse_and_the_plateau():
    t = np.linspace(0.0, 3.0, 3001)
    p = np.where(t >= 1.0, 0.5, 0.0) + np.where((t >= 1.0) & (t <= 1.2), 1.0 - np.abs(t - 1.1) / 0.1, 0.0)
    f = impact_features(t, p, (0.9, 1.25), (1.25, 2.0))
    assert f.peak == pytest.approx(1.5, abs=1e-3) and f.peak_time == pytest.approx(1.1, abs=1e-3)
    assert f.impulse == pytest.approx(0.5 * 0.25 + 0.5 * 0.2 * 1.0, abs=2e-3)   # plateau part + the triangle
    assert f.plateau == pytest.approx(0.5, abs=1e-9)
    # uneven samples (a digitised record): the plateau is a time mean, not a mean of samples
    tu = np.concatenate((np.linspace(1.25, 1.3, 50), [2.0]))
    pu = np.concatenate((np.full(50, 1.0), [0.0]))
    assert impact_features(tu, pu, (1.25, 1.3), (1.25, 2.0)).plateau == pytest.approx((0.05 + 0.35) / 0.75)
    assert math.isnan(impact_features(t, p, (0.9, 1.25), (2.5, 3.5)).plateau)   # beyond the record


# ------------------------------------------------------------------------------------------- the claim
@pytest.mark.data
def test_the_claim_fails_where_an_independent_prediction_is_a_null_in_disguise(monkeypatch):
    case = get_case("dambreak")
    params = case.resolve({})
    delayed = next(n for n in case.null_predictions(params) if n.label.startswith("delayed"))
    honest = skill_table(case)
    assert honest.violations() == []
    disguised = NullPrediction("the record delayed, called a prediction", delayed.result, delayed.targets,
                               expect="skill")
    monkeypatch.setattr(type(case), "independent_predictions", lambda self, p: [disguised])
    wrong = skill_table(case).violations()
    barred = [m for m in delayed.targets if case.spec(m).bar(params) is not None]
    assert len(wrong) == len(barred) and all("does not score below" in line for line in wrong)


@pytest.mark.data
def test_a_table_without_a_climatology_says_so(monkeypatch):
    case = get_case("dambreak")
    nulls = type(case).null_predictions
    monkeypatch.setattr(type(case), "null_predictions",
                        lambda self, p: [n for n in nulls(self, p) if not n.label.startswith(CLIMATOLOGY)])
    assert any("no null named 'climatology'" in line for line in skill_table(case).violations())


def test_a_case_without_independent_predictions_has_no_table():
    case = get_case("hydrostatic")
    assert case.independent_predictions(case.resolve({})) == []
    assert skill_table(case) is None and skill_lines(case) == []


@pytest.mark.data
def test_a_set_up_that_is_not_zhous_has_no_table():
    assert skill_table(get_case("dambreak"), {"column_width": 0.6}) is None


# ------------------------------------------------------------------------------------ describe, report
@pytest.mark.data
def test_describe_prints_the_skill_table(capsys):
    assert main(["describe", "dambreak"]) == 0
    out = capsys.readouterr().out
    skill = out.split("skill (at the defaults)")[1]
    for metric in ("H1_envelope_error", "H2_envelope_error", "P2_peak", "P2_peak_time", "P2_impulse"):
        assert f"\n  {metric} " in skill
    assert "Fluent VoF" in skill and "Buchner (2002)" in skill and "climatology" in skill
    assert "claim holds" in skill


@pytest.mark.data
def test_the_report_page_carries_the_skill_table(tmp_path):
    from sphbench.campaign.report import _case_page
    from sphbench.campaign.store import ResultStore
    page, _ = _case_page(get_case("dambreak"), ResultStore(tmp_path / "store"), tmp_path / "report")
    section = page.split(SKILL_HEADING + "\n")[1]
    assert section.startswith("\nSkill (at the defaults)") and "| P2_peak | 0.041 |" in section
    assert "**claim holds" in section


# the cases scored against measured data (the others against exact or theoretical references)
MEASURED = ("dambreak", "dambreak2", "beach")


@pytest.mark.parametrize("name", MEASURED)
def test_every_case_with_measured_data_holds_the_claim(name):
    """On each barred metric with measured data, an independent prediction beats every null and the
    climatology; a barred metric that no independent prediction targets is listed as such."""
    case = get_case(name)
    table = skill_table(case)
    assert table is not None and table.violations() == []
    assert any(c.label.startswith(CLIMATOLOGY) for c in table.of("null"))
    judged = [m for m in table.rows if table.bars[m] is not None]
    assert judged and all(table.best_independent(m)[0] is not None for m in judged)


def test_the_cases_with_measured_data_are_those_with_independent_predictions():
    from sphbench.cases import CASES
    with_predictions = {name for name, case in CASES.items()
                        if case.independent_predictions(case.resolve({}))}
    assert with_predictions == set(MEASURED)
