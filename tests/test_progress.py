"""A run's progress where stderr is not a terminal (a log file, a batch job): plain lines with the simulated
time, steps/s and the time left (sphbench.run.progress); its durations, shared with the run-size notice."""

import re

import sphbench.run.runner as runner
from sphbench.cases import get_case
from sphbench.run.progress import Progress, duration
from sphbench.workflow.estimate import Estimate

LINE = re.compile(r"^sphbench: hydrostatic t = ([0-9.e+-]+)/0\.2 s, step (\d+), [0-9.]+ steps/s, .+ left$")


def _run(monkeypatch, progress):
    case = get_case("hydrostatic")
    params = case.resolve({"dx": 0.1, "t_end": 0.2, "snapshots": 2})
    monkeypatch.setattr(Progress, "log_every", 0.0)   # a line at every step
    return runner.simulate(case.build(params), case=case.name, parameters=params, progress=progress)


def test_a_run_logged_to_a_file_says_its_simulated_time_and_rate(monkeypatch, capsys):
    result = _run(monkeypatch, None)   # capsys: stderr is not a terminal
    lines = [line for line in capsys.readouterr().err.splitlines() if line.startswith("sphbench: hydrostatic t")]
    assert lines and all(LINE.match(line) for line in lines), lines[:3]
    times = [float(LINE.match(line).group(1)) for line in lines]
    steps = [int(LINE.match(line).group(2)) for line in lines]
    assert times == sorted(times) and 0.0 < times[-1] <= 0.2
    assert steps == sorted(steps) and steps[-1] <= result.steps


def test_progress_false_prints_nothing(monkeypatch, capsys):
    _run(monkeypatch, False)
    assert "steps/s" not in capsys.readouterr().err


def test_duration_reads_in_the_unit_a_reader_expects():
    assert duration(42) == "42 s"
    assert duration(600) == "10 min"
    assert duration(4 * 3600) == "4.0 h"
    assert duration(float("inf")) == "an unknown time"


def test_the_run_size_notice_writes_its_time_as_the_progress_does():
    assert Estimate(1e6, 2**30, 1e5, 4 * 3600).describe().endswith("about 4.0 h on one core")
    assert Estimate(1e6, 2**30, 1e5, float("inf")).describe().endswith(", an unknown time on one core")
