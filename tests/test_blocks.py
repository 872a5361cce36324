"""The building blocks the cases share: every single-phase case with gravity starts from the exact hydrostatic
state of its own EOS, Tait or linearised."""

import numpy as np
import pytest

from sphbench.cases import get_case
from sphbench.cases.base import G

# case -> (a coarse spacing it accepts, the parameter naming the still-water depth over the first column)
CASES = {"hydrostatic": (0.1, "depth"), "dambreak": (0.1, "column_height"), "soliton": (0.01, "depth"),
         "beach": (0.05, "depth")}


@pytest.mark.parametrize("linear", [False, True], ids=["tait", "linear"])
@pytest.mark.parametrize("name", sorted(CASES))
def test_every_case_starts_at_hydrostatic_rest_in_its_own_eos(name, linear):
    dx, depth_name = CASES[name]
    case = get_case(name)
    params = case.resolve({"dx": dx, "linear_eos": linear})
    scene = case.build(params)
    p = scene.particles
    assert scene.eos.linear == linear
    assert np.all(p.u == 0.0) and np.all(p.v == 0.0)
    # one vertical column of particles, bottom to top, with the pressures the scene's own EOS gives them
    column = np.flatnonzero(np.isclose(p.x, p.x.min()))
    column = column[np.argsort(p.y[column])]
    y, rho = p.y[column], p.rho[column]
    pressure = scene.eos.pressure(rho)
    # hydrostatic balance dp/dy = -rho g between neighbours and from the top particle to the free surface
    # (rho0 there), by the trapezoidal rule (its error is below 1e-8 relative here); a Tait column read with
    # the linear EOS, or the reverse, is off by about 3 (rho - rho0) / rho0, 1e-3 to 1e-2
    dp = -np.diff(pressure) / np.diff(y)
    weight = G * 0.5 * (rho[1:] + rho[:-1])
    assert np.max(np.abs(dp / weight - 1.0)) < 1e-6
    surface = G * 0.5 * (rho[-1] + scene.eos.rho0) * (params[depth_name] - y[-1])
    assert pressure[-1] == pytest.approx(surface, rel=1e-6)
