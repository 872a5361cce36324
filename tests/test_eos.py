"""Equations of state (sphbench.core.eos): Tait and linear."""

import math

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp

from sphbench.core.eos import (EquationOfState, density, hydrostatic_density, hydrostatic_jump, internal_energy,
                               jump_series, power, pressure, sound_speed)

EOSES = {
    "tait": EquationOfState(rho0=1000.0, c0=30.0, gamma=7.0),
    "tait_soft": EquationOfState(rho0=1.29, c0=5.0, gamma=1.4),
    "linear": EquationOfState(rho0=1000.0, c0=30.0, linear=True),
}


@pytest.fixture(params=sorted(EOSES))
def eos(request):
    return EOSES[request.param]


def densities(eos, n=301):
    return eos.rho0 * np.linspace(0.6, 1.4, n)


def test_reference_state_has_zero_pressure(eos):
    assert eos.pressure(eos.rho0) == 0.0
    assert eos.density(0.0) == pytest.approx(eos.rho0, rel=1e-15)
    assert eos.internal_energy(eos.rho0) == pytest.approx(0.0, abs=1e-12 * eos.c0**2)
    assert eos.sound_speed(eos.rho0) == pytest.approx(eos.c0, rel=1e-15)


def test_pressure_density_round_trip(eos):
    rho = densities(eos)
    p = eos.pressure(rho)
    assert np.all(np.diff(p) > 0)  # monotone: the inverse is unique
    back = eos.density(p)
    # both directions are a few flops of power/exp: round-off ~ 1e-15; 1e-12 leaves room, catches any slip
    np.testing.assert_allclose(back, rho, rtol=1e-12)
    p2 = np.linspace(-0.5, 2.0, 101) * eos.rho0 * eos.c0**2 / 10
    np.testing.assert_allclose(eos.pressure(eos.density(p2)), p2, rtol=1e-10, atol=1e-9 * eos.rho0 * eos.c0**2)


def test_power_by_squaring_matches_pow():
    """``power``: a whole exponent k <= 16 by repeated squaring, within k units in the last place of pow.

    Each of its at most 2 log2(k) products rounds once and a squaring doubles the error it inherits, so the
    error is at most about (k - 1/2) ulp; pow rounds once more. Fractional exponents (air's gamma 1.4) are pow
    itself, bit for bit. A wrong exponent (one product too few) is off by 1e-3 or more on these bases."""
    bases = np.linspace(0.5, 2.0, 301)
    for k in range(17):
        exact = bases ** float(k)
        got = np.array([power(b, float(k)) for b in bases])
        np.testing.assert_allclose(got, exact, rtol=max(k, 1) * 2.3e-16, atol=0.0)
    for exponent in (0.2, 1.4, 0.5, 17.0, -1.0):
        assert all(power(b, exponent) == b ** exponent for b in bases)


def test_closed_forms():
    e = EOSES["tait"]
    rho = np.array([900.0, 1000.0, 1100.0])
    np.testing.assert_allclose(e.pressure(rho), 1000.0 * 900.0 / 7.0 * ((rho / 1000.0) ** 7 - 1.0), rtol=1e-14)
    lin = EOSES["linear"]
    np.testing.assert_allclose(lin.pressure(rho), 900.0 * (rho - 1000.0), rtol=1e-14, atol=1e-9)
    np.testing.assert_allclose(lin.sound_speed(rho), 30.0)


def test_tait_density_below_cavitation_is_nan():
    """Tait has no density for p <= -rho0 c0^2 / gamma (documented: NaN)."""
    e = EOSES["tait"]
    pmin = -e.rho0 * e.c0**2 / e.gamma
    assert math.isnan(e.density(pmin))
    assert math.isnan(e.density(1.5 * pmin))
    assert e.density(0.999 * pmin) > 0.0
    # the linear EOS is defined everywhere
    assert math.isfinite(EOSES["linear"].density(10 * pmin))


def test_sound_speed_is_sqrt_dp_drho(eos):
    """c^2 = dP/drho, by central differences with step 1e-5 rho0.

    Truncation h^2/6 P''' / P' ~ (gamma-1)(gamma-2) (1e-5)^2 / 6 ~ 5e-10; round-off ~ 1e-16 P / (h P') ~ 1e-12.
    rtol 1e-8.
    """
    rho = densities(eos, 41)
    h = 1e-5 * eos.rho0
    dp = (eos.pressure(rho + h) - eos.pressure(rho - h)) / (2 * h)
    np.testing.assert_allclose(eos.sound_speed(rho) ** 2, dp, rtol=1e-8)


def test_internal_energy_derivative_is_p_over_rho2(eos):
    """de/drho = P/rho^2 (so that m de/dt = P V drho/rho: energy balance of the SPH system).

    Central differences with h = 1e-5 rho0; e varies like P/rho ~ c0^2 (rho - rho0)/rho0, its derivative
    ~ c0^2/rho0. Round-off of e ~ 1e-16 c0^2 over h gives 1e-11 c0^2/rho0; truncation ~ 1e-10 relative.
    Absolute tolerance 1e-8 c0^2/rho0.
    """
    rho = densities(eos, 41)
    h = 1e-5 * eos.rho0
    de = (eos.internal_energy(rho + h) - eos.internal_energy(rho - h)) / (2 * h)
    np.testing.assert_allclose(de, eos.pressure(rho) / rho**2, rtol=1e-7, atol=1e-8 * eos.c0**2 / eos.rho0)
    # positive away from rho0 (it is a minimum there, P changes sign at rho0)
    e = eos.internal_energy(rho)
    assert np.all(e[np.abs(rho - eos.rho0) > 1e-6 * eos.rho0] > 0)


def _ode_density(eos, rho, dphi):
    """Fine numerical integral of drho/dphi = rho / c(rho)^2 from 0 to dphi (independent of the closed form)."""
    sol = solve_ivp(lambda s, r: [r[0] / eos.sound_speed(r[0]) ** 2], (0.0, dphi), [rho], method="DOP853",
                    rtol=1e-13, atol=1e-12 * rho, dense_output=True)
    assert sol.success
    return sol


@pytest.mark.parametrize("rho_rel", (0.95, 1.0, 1.12))
def test_hydrostatic_density_integrates_dp_equals_rho_dphi(eos, rho_rel):
    """hydrostatic_density(rho, dphi) integrates dP = rho dphi exactly.

    Checked two ways: against a DOP853 integration of drho/dphi = rho/c^2 (rtol 1e-13), and by the pressure
    increment P(rho_new) - P(rho) against the quadrature of rho(phi) dphi along that solution. dphi up to
    +-0.1 c0^2 (a density change of ~10 %, where the first-order guess rho dphi is off by ~5 %); rtol 1e-9.
    """
    rho = rho_rel * eos.rho0
    args = eos.args
    for frac in (-0.1, -0.03, 0.01, 0.05, 0.1):
        dphi = frac * eos.c0**2
        new = hydrostatic_density(rho, dphi, *args)
        sol = _ode_density(eos, rho, dphi)
        assert new == pytest.approx(sol.y[0, -1], rel=1e-9)
        integral, _ = quad(lambda s: sol.sol(s)[0], 0.0, dphi, epsabs=0.0, epsrel=1e-13)
        dp = eos.pressure(new) - eos.pressure(rho)
        assert dp == pytest.approx(integral, rel=1e-9)
        # first order: dP = rho dphi (1 + dphi / (2 c^2) + ...): allow twice the second-order term
        assert dp == pytest.approx(rho * dphi, rel=abs(dphi) / eos.sound_speed(rho) ** 2)
        assert abs(dp - rho * dphi) > 0.2 * abs(rho * dphi * dphi) / eos.sound_speed(rho) ** 2
    assert hydrostatic_density(rho, 0.0, *args) == rho


def test_hydrostatic_density_group_property(eos):
    """Integrating over a then b equals integrating over a + b (an exact integral of an ODE in phi)."""
    args = eos.args
    rho = 1.03 * eos.rho0
    a, b = 0.02 * eos.c0**2, -0.05 * eos.c0**2
    two_steps = hydrostatic_density(hydrostatic_density(rho, a, *args), b, *args)
    assert two_steps == pytest.approx(hydrostatic_density(rho, a + b, *args), rel=1e-13)


def test_hydrostatic_density_tait_beyond_vacuum_is_zero():
    """Tait: a potential drop too large for the EOS gives zero density (documented base <= 0 branch)."""
    e = EOSES["tait"]
    c2 = e.c0**2
    assert hydrostatic_density(e.rho0, -c2, *e.args) == 0.0  # base = 1 - (gamma - 1) < 0
    assert hydrostatic_density(e.rho0, -0.5 * c2 / (e.gamma - 1.0), *e.args) > 0.0


def test_numba_helpers_match_wrappers(eos):
    args = eos.args
    rho = 1.07 * eos.rho0
    assert pressure(rho, *args) == eos.pressure(rho)
    assert sound_speed(rho, *args) == eos.sound_speed(rho)
    assert internal_energy(rho, *args) == eos.internal_energy(rho)
    assert density(pressure(rho, *args), *args) == pytest.approx(rho, rel=1e-14)
    # wrappers keep shapes: scalar in, float out; array in, array out
    assert isinstance(eos.pressure(rho), float)
    assert eos.pressure(np.full((2, 3), rho)).shape == (2, 3)


@pytest.mark.parametrize("kwargs,name", [
    ({"rho0": 0.0}, "rho0"), ({"rho0": -1.0}, "rho0"), ({"rho0": math.nan}, "rho0"), ({"rho0": math.inf}, "rho0"),
    ({"c0": 0.0}, "c0"), ({"c0": -3.0}, "c0"), ({"c0": math.nan}, "c0"), ({"c0": math.inf}, "c0"),
    ({"gamma": 0.5}, "gamma"), ({"gamma": math.nan}, "gamma"), ({"gamma": math.inf}, "gamma"),
    ({"gamma": -7.0}, "gamma"),
])
def test_bad_parameters_raise_value_error_naming_them(kwargs, name):
    with pytest.raises(ValueError, match=rf"^{name} must"):
        EquationOfState(**kwargs)


def test_args_order():
    e = EquationOfState(rho0=998.0, c0=12.0, gamma=3.0, linear=True)
    assert e.args == (998.0, 12.0, 3.0, True)


def test_tait_gamma_one_is_usable():
    """Tait with gamma = 1 is P = c0^2 (rho - rho0), i.e. the linear EOS: every helper must work and agree."""
    tait1 = EquationOfState(rho0=1000.0, c0=30.0, gamma=1.0)
    lin = EquationOfState(rho0=1000.0, c0=30.0, linear=True)
    rho = 1100.0
    assert tait1.pressure(rho) == pytest.approx(lin.pressure(rho))
    assert tait1.internal_energy(rho) == pytest.approx(lin.internal_energy(rho))
    assert hydrostatic_density(rho, 50.0, *tait1.args) == pytest.approx(hydrostatic_density(rho, 50.0, *lin.args))


@pytest.mark.parametrize("eos", (EOSES["tait"], EOSES["tait_soft"], EOSES["linear"]), ids=("tait", "soft", "linear"))
def test_hydrostatic_jump_is_third_order_series(eos):
    """hydrostatic_jump(rho, dphi, 1/c^2) = hydrostatic_density(rho, dphi) - rho to third order in x = dphi/c^2.

    The first neglected term of (1 + (g-1) x)^(1/(g-1)) - 1 is (2-g)(3-2g)(4-3g)/24 x^4 (Tait; x^4/24 for the
    linear EOS's exp(x) - 1): the relative error must be that coefficient times x^3, within 20 % for
    |x| <= 1e-2 (so the series is exact through x^3 and no lower-order term is wrong).
    For gamma = 7 the coefficient is 38.96 (the docstring's "about 10 x^3" understates it by 4x).
    """
    g = eos.gamma
    series = jump_series(g, eos.linear)
    coef = 1.0 / 24.0 if eos.linear else abs((2 - g) * (3 - 2 * g) * (4 - 3 * g)) / 24.0
    for rho in (0.97 * eos.rho0, 1.05 * eos.rho0):
        c2 = eos.sound_speed(rho) ** 2
        for x in (-1e-2, -3e-3, 2e-3, 1e-2):
            exact = hydrostatic_density(rho, x * c2, *eos.args) - rho
            approx = hydrostatic_jump(rho, x * c2, 1.0 / c2, series)
            rel = abs(approx - exact) / abs(exact)
            assert rel == pytest.approx(coef * abs(x) ** 3, rel=0.2)
    assert hydrostatic_jump(eos.rho0, 0.0, 1.0 / eos.c0**2, series) == 0.0
