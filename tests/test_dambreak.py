"""Dam break against Zhou et al. (1999): the VoF yardstick behind the tolerances, and the ci validation run."""

import os
from pathlib import Path

import numpy as np
import pytest

from sphbench.cases import get_case
from sphbench.cases.dambreak import G, VOF_ERRORS, _aligned_metric
from sphbench.runner import simulate

references_data = pytest.importorskip("references.data")


def _zhou():
    try:
        return references_data.load_zhou_dambreak()
    except references_data.DataUnavailable as err:
        pytest.skip(f"Zhou et al. data unavailable: {err}")


def _vof_series(name):
    root = os.environ.get("SPHBENCH_DATA_DIR")
    path = Path(root or "") / f"zhou1999_numerical_fluent_abdolmaleki2004_{name}.csv"
    if not root or not path.exists():
        pytest.skip("the VoF comparison series needs SPHBENCH_DATA_DIR")
    rows = [line for line in path.read_text().splitlines() if line and not line.startswith("#")][1:]
    data = np.array([[float(v) for v in line.split(",")] for line in rows])
    data = data[np.argsort(data[:, 0], kind="stable")]
    data = data[np.concatenate(([True], np.diff(data[:, 0]) > 0))]
    return data[:, 0], data[:, 1]


@pytest.mark.data
def test_vof_yardstick_matches_the_tolerance_constants():
    zhou = _zhou()
    H = 0.6
    for name, series, scale, level in (("H1", zhou.h1, H, 0.05 * H), ("H2", zhou.h2, H, 0.05 * H),
                                       ("P2", zhou.p2, 1000 * G * H, 0.2 * 1000 * G * H)):
        t_nd, v_nd = _vof_series(name.lower())
        t = t_nd / np.sqrt(G / H)
        v = v_nd * scale  # the VoF file is in h/H and p/(rho g H)
        metric = _aligned_metric(name, t, v, series.t, series.values, scale, level, tolerance=1.0)
        assert metric.error == pytest.approx(VOF_ERRORS[name], abs=1e-3)


@pytest.mark.validation
@pytest.mark.data
def test_dambreak_ci_validation():
    _zhou()
    case = get_case("dambreak")
    params = case.resolve({"dx": 0.03})
    result = simulate(case.build(params), case=case.name, parameters=params, progress=False)
    assert result.stable, result.diagnosis
    metrics = {m.name: m for m in case.score(result)}
    assert set(metrics) == {"H1_error", "H2_error", "P2_error", "front_error"}
    for m in metrics.values():
        assert m.passed, m
    # the toe grazes the floor now and then; a handful of elastic reflections per step would mean a leak
    assert result.solver["wall_reflections"] < 0.5 * result.steps
