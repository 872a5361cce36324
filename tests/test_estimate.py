"""The cost of a run, estimated before any particle array exists: refused when it cannot fit, announced when
it is large, silent for the cases' own runs."""

import io
import re

import pytest

from sphbench.cases import CASES, get_case
from sphbench.workflow import estimate as est


@pytest.mark.parametrize("name", sorted(CASES))
def test_the_particle_count_is_the_built_scenes_within_three_percent(name):
    """At an eighth of the default spacing; the beach's is the furthest (2.7% under: its slope's fill)."""
    case = get_case(name)
    params = case.resolve({"dx": case.parameter("dx").default / 8})
    predicted = est.estimate(case, params).particles
    assert predicted == pytest.approx(case.build(params).particles.count, rel=0.03)


def test_the_steps_follow_the_cfl_time_step_or_the_given_one():
    case = get_case("hydrostatic")
    params = case.resolve({"dx": 0.025})
    scene = case.build(params)
    assert est.estimate(case, params).steps == pytest.approx(params["t_end"] / scene.time_step(), abs=1)
    given = case.resolve({"dx": 0.025, "dt": 1e-4})
    assert est.estimate(case, given).steps == pytest.approx(1e4, abs=1)


def test_a_run_larger_than_the_memory_available_is_refused_with_a_spacing_that_fits(monkeypatch):
    case = get_case("dambreak")
    monkeypatch.setattr(est, "available_memory", lambda: 300 * 2**20)
    params = case.resolve({"dx": 0.002})
    with pytest.raises(est.RunTooLarge, match=r"more memory than the 300 MiB available; choose dx >= ") as err:
        est.check_run_size(case, params, stream=io.StringIO())
    fits = float(re.search(r"choose dx >= ([0-9.e+-]+) m", str(err.value)).group(1))
    assert fits > 0.002
    est.check_run_size(case, case.resolve({"dx": fits * 1.01}), stream=io.StringIO())   # no error


def test_a_spacing_whose_count_overflows_is_refused():
    case = get_case("dambreak")
    with pytest.raises(est.RunTooLarge, match="particle count overflows"):
        est.check_run_size(case, case.resolve({"dx": 1e-300}), stream=io.StringIO())


def test_a_large_run_is_announced_with_its_count_memory_and_steps(monkeypatch):
    case = get_case("dambreak")
    monkeypatch.setattr(est, "available_memory", lambda: 64 * 2**30)
    stream = io.StringIO()
    est.check_run_size(case, case.resolve({"dx": 1e-3}), stream=stream)
    line = stream.getvalue().strip()
    assert len(line.splitlines()) == 1
    assert "about 7.2e+05 particles" in line and "MiB of memory" in line and "5.42e+04 steps" in line
    quiet = io.StringIO()
    est.check_run_size(case, case.resolve({"dx": 1e-3}), stream=quiet, announce=False)
    assert quiet.getvalue() == ""


@pytest.mark.parametrize("name", sorted(CASES))
def test_the_cases_default_runs_are_not_announced(name):
    case = get_case(name)
    stream = io.StringIO()
    est.check_run_size(case, case.resolve({}), stream=stream)
    assert stream.getvalue() == ""
