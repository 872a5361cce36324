"""The long-time drift of a tank at rest (sphbench.campaign.drift): its measures on known inputs, which runs
count as drift runs, and the report section on a real (shortened) run."""

import math

import numpy as np
import pytest

from sphbench.campaign import drift
from sphbench.campaign.store import ResultStore
from sphbench.campaign.sweep import plan, run_sweep
from sphbench.cases import get_case


def test_disorder_is_zero_on_a_lattice_and_grows_with_jitter():
    gx, gy = np.meshgrid(np.arange(20) * 0.1, np.arange(15) * 0.1)
    lattice = np.column_stack((gx.ravel(), gy.ravel()))
    assert drift.nearest_neighbour_disorder(lattice) == pytest.approx(0.0, abs=1e-12)
    rng = np.random.default_rng(1)
    small, large = (drift.nearest_neighbour_disorder(lattice + rng.normal(0.0, s, lattice.shape))
                    for s in (0.002, 0.02))
    assert 0.0 < small < large


def test_exact_density_band_of_tait_and_linear_water():
    """Over heights dx/2 to H - dx/2: Tait r = (1 + (gamma - 1) g (H - y) / c0^2)^(1/(gamma - 1)),
    linear r = exp(g (H - y) / c0^2) (dp/dy = -rho g integrated in closed form)."""
    class Result:
        scene = {"eos": {"rho0": 1000.0, "c0": 44.3, "gamma": 7.0, "linear": False}}
    H, dx, c2 = 1.0, 0.1, 44.3 ** 2
    tait = (1 + 6 * 9.81 * (H - dx / 2) / c2) ** (1 / 6) - (1 + 6 * 9.81 * (dx / 2) / c2) ** (1 / 6)
    assert drift.exact_density_band(Result, H, dx) == pytest.approx(tait, rel=1e-6)
    Result.scene = {"eos": {"rho0": 1000.0, "c0": 44.3, "gamma": 7.0, "linear": True}}
    linear = math.exp(9.81 * (H - dx / 2) / c2) - math.exp(9.81 * (dx / 2) / c2)
    assert drift.exact_density_band(Result, H, dx) == pytest.approx(linear, rel=1e-6)


def test_drift_runs_are_the_long_ones_finest_per_scheme():
    case = get_case("hydrostatic")
    T = 100.0 / math.sqrt(9.81 / 1.0)   # LONG_RUN at depth 1 m
    def summary(dx, t_end, diffusion):
        return {"parameters": {**case.resolve({"dx": dx, "t_end": t_end, "diffusion": diffusion})}, "dx": dx}
    runs = [summary(0.1, T, "rusanov"), summary(0.05, T, "rusanov"), summary(0.05, 0.5 * T, "delta"),
            summary(0.1, 2 * T, "delta")]
    chosen = drift.drift_runs(case, runs)
    assert list(chosen) == ["delta", "rusanov"]
    assert chosen["rusanov"]["parameters"]["dx"] == 0.05 and chosen["delta"]["parameters"]["t_end"] == 2 * T
    assert drift.drift_runs(get_case("dambreak"), runs) == {}   # not a tank at rest


def test_drift_section_of_a_real_run(tmp_path, monkeypatch):
    """A shortened drift run (the threshold lowered to 2 sqrt(H/g)): the section's table and figure."""
    monkeypatch.setattr(drift, "LONG_RUN", 2.0)
    case = get_case("hydrostatic")
    store = ResultStore(tmp_path / "store")
    jobs = plan(case, store, "none", schemes=["rusanov", "delta"], params=["dx=0.1"],
                fixed={"t_end": 0.7, "snapshots": 4})
    run_sweep(jobs, log=lambda *_: None)
    lines = drift.drift_section(case, store.summaries("hydrostatic"), tmp_path / "figures")
    rows = [line for line in lines if line.startswith("| delta |") or line.startswith("| rusanov |")]
    assert len(rows) == 2 and (tmp_path / "figures" / "drift.png").is_file()
    # the tank starts at rest on a lattice: it stays nearly so over two time units
    for row in rows:
        cells = [c.strip() for c in row.strip("|").split("|")]
        speed, disorder = float(cells[3]), float(cells[6])
        assert 0.0 < speed < 0.05 and 0.0 <= disorder < 0.1
