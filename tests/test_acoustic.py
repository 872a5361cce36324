"""A wall-pressure reading split into the model's acoustics and the flow's, and a transducer's response.

The scene where the acoustic spike is known: a 1-D water hammer. A block of water L long fills a channel
between a floor and a lid (slip walls) and moves at U onto the wall x = 0; the wall reads Joukowsky's
rho0 c0 U until the rarefaction from the block's free back returns, 2 L / c0 later. The plateau holds rho0 c0 U
to first order in the Mach number U / c0 (here 0.05 and 0.025): the bar is 10 %, twice the larger Mach number,
and covers the kernel's truncation at the wall.
"""

import json
import math

import numpy as np
import pytest

from sphbench.cases.base import G
from sphbench.cases.blocks import water_at_rest
from sphbench.cli import main
from sphbench.core.eos import EquationOfState
from sphbench.core.scene import Particles, Scene
from sphbench.core.scheme import Scheme
from sphbench.core.walls import box_walls
from sphbench.evaluation.acoustic import (compare_sound_speeds, peak_in, split_by_sound_speed,
                                          transducer_reading)
from sphbench.run.probes import WallSensor, first_order_response
from sphbench.run.runner import simulate

RHO0, U, L, H, DX = 1000.0, 1.0, 0.4, 0.2, 0.02
SPEEDS = (20.0, 40.0)


def hammer(c0, response_time=0.0):
    """The water hammer at sound speed c0 (module docstring), run for 1.5 x 2 L / c0; its result."""
    block = Particles.lattice(np.arange(0.5 * DX, L, DX), np.arange(0.5 * DX, H, DX), DX, RHO0, u=-U)
    duration = 2.0 * L / c0
    sensor = WallSensor("wall", "left", 0.5 * H, 0.5 * H, response_time=response_time)
    scene = Scene(name="hammer", particles=block, eos=EquationOfState(RHO0, c0, 7.0), dx=DX, t_end=1.5 * duration,
                  domain=(-0.2, 2.0, -0.2, H + 0.2), walls=box_walls(0.0, 1.5, 0.0, H, top=True),
                  gravity=(0.0, 0.0), scheme=Scheme(), probes=[sensor], output_interval=duration / 100)
    result = simulate(scene)
    assert result.stable
    return result


@pytest.fixture(scope="module")
def hammers():
    return {c0: hammer(c0) for c0 in SPEEDS}


def _face(result):
    s = result.probes["wall"]
    return s.time, np.asarray(s.values, float)[:, 0]


def test_the_water_hammer_reads_joukowsky(hammers):
    for c0, result in hammers.items():
        t, p = _face(result)
        duration = 2.0 * L / c0
        plateau = p[(t > 0.3 * duration) & (t < 0.8 * duration)].mean()
        assert plateau == pytest.approx(RHO0 * c0 * U, rel=0.1), c0
        assert p[t > 1.2 * duration].max() < 0.5 * plateau   # the rarefaction has come back: the spike is over


def test_the_spike_is_found_acoustic_and_its_speed_is_the_impact_speed(hammers):
    a, b = hammers[SPEEDS[0]], hammers[SPEEDS[1]]
    (row,) = compare_sound_speeds(a, b)
    assert row["probe"] == "wall" and row["verdict"] == "acoustic"
    assert row["acoustic_share"] > 0.9    # all of it scales with c0 (the overshoot of the front included)
    assert row["implied_speed"] == pytest.approx(U, rel=0.3)


def test_a_hydrodynamic_peak_does_not_scale_with_the_sound_speed():
    split = split_by_sound_speed(5000.0, 20.0, 5000.0, 40.0)
    assert split.acoustic_share == 0.0 and split.verdict == "hydrodynamic"
    half = split_by_sound_speed(2 * 20.0 * 100.0, 20.0, 20.0 * 100.0 + 40.0 * 100.0, 40.0)   # A c0 = B at c0_a
    assert half.acoustic_share == pytest.approx(0.5) and half.verdict == "hydrodynamic"
    assert split_by_sound_speed(1e4, 20.0, 2e4, 40.0).verdict == "acoustic"
    with pytest.raises(ValueError, match="two different"):
        split_by_sound_speed(1.0, 20.0, 2.0, 20.0)


def still_water(c0):
    """The channel full of water at rest under gravity, at its exact hydrostatic densities, for 0.2 s."""
    rest = water_at_rest(H, c0, {"linear_eos": False})
    block = Particles.lattice(np.arange(0.5 * DX, L, DX), np.arange(0.5 * DX, H, DX), DX, lambda x, y: rest.density(y))
    scene = Scene(name="still", particles=block, eos=EquationOfState(RHO0, c0, 7.0), dx=DX, t_end=0.2,
                  domain=(-0.2, L + 0.2, -0.2, H + 0.2), walls=box_walls(0.0, L, 0.0, H, top=True),
                  gravity=(0.0, -G), scheme=Scheme(), probes=[WallSensor("wall", "left", 0.5 * H, 0.5 * H)])
    return simulate(scene)


def test_still_water_reads_hydrostatics_at_either_sound_speed():
    """Its wall pressure rho0 g H / 2 at mid-depth is the flow's, not the model's acoustics: it does not
    scale with c0."""
    runs = [still_water(c0) for c0 in SPEEDS]
    (row,) = compare_sound_speeds(*runs)
    assert row["peak"][0] == pytest.approx(RHO0 * G * 0.5 * H, rel=0.1)
    assert row["verdict"] == "hydrodynamic" and abs(row["acoustic_share"]) < 0.1


def test_a_transducer_reads_the_first_order_response_of_the_face():
    c0 = SPEEDS[0]
    duration = 2.0 * L / c0
    tau = 5.0 * duration                      # a slow transducer: it reads the spike far below its peak
    result = hammer(c0, response_time=tau)
    s = result.probes["wall"]
    assert s.columns == ["wall", "wall_transducer"]
    face, reading = np.asarray(s.values, float).T
    assert np.allclose(reading, transducer_reading(s.time, face, tau))   # the probe and the function agree
    # a pulse P lasting T through a first-order sensor peaks at P (1 - exp(-T / tau)): T the time the face
    # reads above half of Joukowsky's pressure, about 0.8 x 2 L / c0 (the kernel rounds the front and the back)
    above = s.time[face > 0.5 * RHO0 * c0 * U]
    pulse = above[-1] - above[0]
    assert 0.6 * duration < pulse < 1.1 * duration
    _, peak = peak_in(s.time, reading)
    assert peak == pytest.approx(RHO0 * c0 * U * (1 - math.exp(-pulse / tau)), rel=0.1)
    assert peak < 0.25 * face.max()


def test_the_first_order_response_is_exact_for_a_linear_input():
    tau, h = 0.3, 0.7
    # a ramp x = s t from equilibrium at 0: y(t) = s (t - tau (1 - exp(-t / tau)))
    assert first_order_response(0.0, 0.0, 2.0 * h, h, tau) == pytest.approx(2.0 * (h - tau * (1 - math.exp(-h / tau))))
    assert first_order_response(1.0, 3.0, 3.0, h, tau) == pytest.approx(3.0 - 2.0 * math.exp(-h / tau))
    assert first_order_response(1.0, 3.0, 5.0, h, 0.0) == 5.0      # no time constant: the face itself
    t = np.linspace(0.0, 1.0, 11)
    fine = np.linspace(0.0, 1.0, 1001)
    # sampling does not change the reading of a piecewise-linear input
    assert transducer_reading(t, t, tau)[-1] == pytest.approx(transducer_reading(fine, fine, tau)[-1], rel=1e-12)


def test_the_command_line_splits_a_case_s_wall_sensor(tmp_path, capsys):
    """Still water in the hydrostatic case, at two sound speeds, read by a user's pressure probe."""
    paths = []
    for factor in (10, 20):
        paths.append(str(tmp_path / f"still_{factor}.h5"))
        assert main(["run", "hydrostatic", "--dx", "0.1", "--t-end", "0.2", "--set", f"sound_speed_factor={factor}",
                     "--probe", "pressure:x=0,y=0.25,size=0.1,name=side", "--out", paths[-1]]) in (0, 4)
    capsys.readouterr()
    assert main(["acoustic", *paths]) == 0
    out = capsys.readouterr().out
    assert "side" in out and out.strip().endswith("hydrodynamic")
    assert main(["acoustic", *paths, "--json"]) == 0
    (row,) = json.loads(capsys.readouterr().out)["probes"]
    assert row["probe"] == "side" and row["verdict"] == "hydrodynamic" and row["c0"][1] == 2 * row["c0"][0]
    assert main(["acoustic", paths[0], paths[0]]) == 2
    assert "two different positive sound speeds" in capsys.readouterr().err
    assert main(["acoustic", *paths, "--probe", "nowhere"]) == 2
    assert "'nowhere' is not a probe" in capsys.readouterr().err


def test_a_user_pressure_probe_takes_a_response_time():
    from sphbench.run.user_probes import ProbeSpecError, parse_probe
    spec = parse_probe("pressure:x=3.22,y=0.16,response=1e-3")
    assert spec.values["response"] == 1e-3
    with pytest.raises(ProbeSpecError, match="response must be > 0 s"):
        parse_probe("pressure:x=3.22,y=0.16,response=0")
