"""Every bar of every case discriminates: null predictions fed through the case's own scoring fail it, and the
reference written as a run (where a case can write one) passes it. A metric added with a bar but without null
predictions fails the coverage check, so none can slip past."""

import pytest

from sphbench.cases import CASES, get_case
from sphbench.evaluation.falsify import MIN_NULLS, coverage, falsify


_ROWS = {}


def _rows(name, overrides):
    """The falsification table of a case at a parameter point, computed once for the tests that read it."""
    case = get_case(name)   # the digitised data ship with the package: missing data is a failure, not a skip
    key = (name, tuple(sorted(overrides.items())))
    if key not in _ROWS:
        _ROWS[key] = falsify(case, overrides)
    return case, _ROWS[key]


@pytest.mark.parametrize("name", sorted(CASES))
def test_null_predictions_fail_and_the_reference_passes(name):
    case = get_case(name)
    for overrides in case.falsification_parameters():
        _, rows = _rows(name, overrides)
        wrong = [(r["prediction"], r["metric"], r["verdict"], r["error"], r["tolerance"])
                 for r in rows if not r["ok"]]
        assert not wrong, f"{name} {overrides}: verdicts not as expected: {wrong}"


@pytest.mark.parametrize("name", sorted(CASES))
def test_every_barred_metric_has_falsification_coverage(name):
    case = get_case(name)
    for overrides in case.falsification_parameters():
        _, rows = _rows(name, overrides)
        counts = coverage(case, rows, case.resolve(overrides))
        short = {metric: n for metric, n in counts.items() if n < MIN_NULLS}
        assert not short, f"{name} {overrides}: barred metrics failed by fewer than {MIN_NULLS} nulls: {short}"


@pytest.mark.parametrize("name", sorted(CASES))
def test_every_metric_declares_its_bar_source(name):
    for spec in get_case(name).metrics:
        assert len(spec.source) > 20, f"{name}.{spec.name}: the source of its bar (or why none) is missing"
        if spec.expected_order is not None:
            assert spec.order_source, f"{name}.{spec.name}: an expected order without its source"
