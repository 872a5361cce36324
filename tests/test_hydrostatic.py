"""Self-tests of the exact hydrostatic reference (references.hydrostatic), independent of SPH."""

from decimal import Decimal, localcontext

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp

from references.hydrostatic import HydrostaticColumn, HydrostaticSolution, HydrostaticStack, Layer

G = 9.81
EPS = np.finfo(float).eps


def soft_stack(p_top=0.0, bottom=0.0):
    """Three strongly compressible layers (g H / c^2 ~ 0.1 - 0.4): every effect is visible."""
    return HydrostaticStack(
        [
            Layer(thickness=1.7, rho0=1000.0, c0=8.0, gamma=7.0, eos="tait"),
            Layer(thickness=0.9, rho0=800.0, c0=6.0, eos="linear"),
            Layer(thickness=1.3, rho0=1.29, c0=5.0, gamma=1.4, eos="tait"),
        ],
        g=G,
        p_top=p_top,
        bottom=bottom,
    )


def interior_points(stack, h, n=40):
    """Heights inside each layer, at least 2h away from every boundary."""
    pts = []
    for k in range(stack.n_layers):
        lo, hi = stack.boundaries[k] + 2 * h, stack.boundaries[k + 1] - 2 * h
        pts.append(np.linspace(lo, hi, n))
    return np.concatenate(pts)


def local_c2_gamma(stack, y):
    """Local sound speed squared and effective exponent (1 for linear) at heights y."""
    k = stack.layer_index(y)
    rho = stack.density(y)
    c2 = np.empty_like(rho)
    gam = np.empty_like(rho)
    for j, layer in enumerate(stack.layers):
        m = k == j
        c2[m] = layer.sound_speed(rho[m]) ** 2
        gam[m] = 1.0 if layer.is_linear else layer.gamma
    return c2, gam


# --- (a) the ODE dP/dy = -rho g -------------------------------------------------------------
def test_ode_centred_difference_matches_truncation_term():
    """Centred difference D = P' + h^2/6 P''' + O(h^4); here P''' = -(2 - gamma) g^3 rho / c^4.

    After removing that exactly known h^2 term, what is left must be at the level of the
    round-off of the difference quotient, eps*|P|/h, i.e. the closed form satisfies the ODE to
    round-off. The soft layers make the h^2 term ~1e-7 relative, far above round-off.
    """
    stack = soft_stack(p_top=350.0)
    h = 1e-3
    y = interior_points(stack, h)
    D = (stack.pressure(y + h) - stack.pressure(y - h)) / (2 * h)
    rho = stack.density(y)
    c2, gam = local_c2_gamma(stack, y)
    trunc = -(2.0 - gam) * G**3 * rho / c2**2 * h**2 / 6.0
    residual = D - (-rho * G)
    roundoff = 8 * EPS * np.abs(stack.pressure(y)) / h + 4 * EPS * rho * G
    assert np.all(np.abs(residual - trunc) <= roundoff + 1e-3 * np.abs(trunc))
    # the finite difference itself is only second-order accurate: the raw residual is the h^2 term
    where = np.abs(trunc) > 100 * roundoff
    assert where.sum() > 50
    np.testing.assert_allclose(residual[where], trunc[where], rtol=2e-3)


def test_ode_stiff_water_to_roundoff():
    """Stiff water (c0 = 1480 m/s, depth 2.5 m): the h^2 term ~1e-14 is below round-off."""
    col = HydrostaticColumn(2.5, c0=1480.0)
    h = 1e-3
    y = np.linspace(2 * h, 2.5 - 2 * h, 400)
    D = (col.pressure(y + h) - col.pressure(y - h)) / (2 * h)
    rho = col.density(y)
    trunc_bound = abs(2 - 7) * G**2 / 1480.0**4 * h**2 / 6.0  # relative h^2/6 |P'''|/(rho g)
    roundoff_bound = 8 * EPS * col.bottom_pressure / (h * rho.min() * G)
    rel = np.abs(D + rho * G) / (rho * G)
    assert rel.max() <= trunc_bound + roundoff_bound
    assert rel.max() < 1e-11


def test_agrees_with_independent_ode_integration():
    stack = soft_stack(p_top=1200.0)
    y_eval = np.linspace(stack.y_top, stack.bottom, 200)
    p_num = np.empty_like(y_eval)
    p = stack.p_top
    for k in range(stack.n_layers - 1, -1, -1):  # integrate top-down, layer by layer
        layer = stack.layers[k]
        y0, y1 = stack.boundaries[k + 1], stack.boundaries[k]
        m = (y_eval <= y0) & (y_eval >= y1)
        sol = solve_ivp(
            lambda yy, pp: -layer.eos_density(pp) * G,
            (y0, y1),
            [p],
            t_eval=y_eval[m],
            rtol=1e-12,
            atol=1e-12,
            method="DOP853",
        )
        p_num[m] = sol.y[0]
        p = solve_ivp(
            lambda yy, pp: -layer.eos_density(pp) * G, (y0, y1), [p], rtol=1e-12, atol=1e-12,
            method="DOP853",
        ).y[0, -1]
    np.testing.assert_allclose(stack.pressure(y_eval), p_num, rtol=1e-9)


def test_closed_form_has_no_cancellation_against_40_digit_arithmetic():
    """Naive evaluation of B((rho/rho0)^gamma - 1) loses ~log10(c0^2/gH) digits; ours must not."""
    depth = 0.6
    for c0, gamma, eos in [(3.0, 7.0, "tait"), (24.3, 7.0, "tait"), (1480.0, 7.0, "tait"),
                           (1e5, 7.0, "tait"), (343.0, 1.4, "tait"), (50.0, 1.0, "linear")]:
        col = HydrostaticColumn(depth, 1000.0, c0=c0, gamma=gamma, eos=eos)
        ys = [0.0, 0.1, 0.35, 0.59]
        with localcontext() as ctx:
            ctx.prec = 40
            for y in ys:
                d = Decimal(depth) - Decimal(y)
                x = Decimal(G) * d / Decimal(c0) ** 2
                if eos == "linear":
                    r = x.exp()  # rho / rho0
                    p_exact = Decimal(1000.0) * Decimal(c0) ** 2 * (r - 1)
                else:
                    gm1 = Decimal(gamma) - 1
                    r = (1 + gm1 * x) ** (1 / gm1)
                    p_exact = Decimal(1000.0) * Decimal(c0) ** 2 / Decimal(gamma) * (r ** Decimal(gamma) - 1)
                rho_exact = 1000 * r
                assert abs(Decimal(float(col.pressure(y))) - p_exact) <= Decimal(1e-14) * p_exact
                assert abs(Decimal(float(col.density(y))) - rho_exact) <= Decimal(4e-16) * rho_exact


# --- (b) momentum balance over each layer ---------------------------------------------------
@pytest.mark.parametrize("p_top", [0.0, 2.5e4])
def test_weight_of_each_layer_equals_its_pressure_difference(p_top):
    stack = soft_stack(p_top=p_top, bottom=-0.4)
    p_tops, p_bots = stack.layer_top_pressures(), stack.layer_bottom_pressures()
    for k in range(stack.n_layers):
        a, b = stack.boundaries[k], stack.boundaries[k + 1]
        # integrate strictly inside the layer (the density jumps at its ends)
        weight = quad(lambda yy: G * float(stack.density(yy)), a, b, epsabs=0.0, epsrel=1e-13,
                      points=None, limit=200)[0]
        assert weight == pytest.approx(p_bots[k] - p_tops[k], rel=1e-12)
    # pressure is continuous across interfaces, density jumps to each side's EOS value
    p_int = stack.interface_pressures()
    np.testing.assert_array_equal(p_int, p_tops[:-1])
    np.testing.assert_allclose(p_int, p_bots[1:], rtol=1e-15)
    for k, yi in enumerate(stack.boundaries[1:-1]):
        assert stack.pressure(yi) == pytest.approx(p_int[k], rel=1e-15)
        assert stack.density(yi) == pytest.approx(float(stack.layers[k + 1].eos_density(p_int[k])), rel=1e-14)
        below = stack.density(yi - 1e-9)
        assert below == pytest.approx(float(stack.layers[k].eos_density(p_int[k])), rel=1e-9)
    assert stack.pressure(stack.y_top) == p_top


def test_mass_per_width_closed_form_agrees_with_quadrature():
    for stack in (soft_stack(p_top=500.0), HydrostaticColumn(2.5, c0=30.0, eos="linear"),
                  HydrostaticColumn(0.6, c0=1480.0)):
        exact, numeric = stack.mass_per_width(), stack.mass_per_width(method="quad")
        assert exact.shape == (stack.n_layers,)
        np.testing.assert_allclose(exact, numeric, rtol=1e-12)
        dp = stack.layer_bottom_pressures() - stack.layer_top_pressures()
        np.testing.assert_allclose(exact * stack.g, dp, rtol=1e-12)
    # heavier than the incompressible mass: the fluid is compressed by its own weight
    col = HydrostaticColumn(2.5, c0=20.0)
    assert col.mass_per_width()[0] > 1000.0 * 2.5
    with pytest.raises(ValueError, match="method"):
        col.mass_per_width(method="simpson")


# --- (c) incompressible limit ---------------------------------------------------------------
def test_incompressible_limit_converges_like_inverse_c0_squared():
    depth = 2.5
    y = np.array([0.0, 0.7, 1.9])
    d = depth - y
    diffs = []
    for c0 in (20.0, 40.0, 80.0, 160.0, 320.0):
        col = HydrostaticColumn(depth, 1000.0, c0=c0)
        np.testing.assert_allclose(col.incompressible_pressure(y), 1000.0 * G * d, rtol=1e-15)
        diff = col.pressure(y) - 1000.0 * G * d
        assert np.all(diff > 0)
        # leading term rho0 g^2 d^2 / (2 c0^2), the same for every EOS
        np.testing.assert_allclose(diff / (1000.0 * G**2 * d**2 / (2 * c0**2)), 1.0,
                                   atol=1.5 * G * depth / c0**2 * 7)
        diffs.append(diff)
    ratios = [a / b for a, b in zip(diffs, diffs[1:])]
    for r in ratios:
        assert np.all(np.abs(r - 4.0) < 0.3)
    assert np.all(np.abs(ratios[-1] - 4.0) < 0.02)


def test_incompressible_pressure_is_piecewise_linear():
    stack = soft_stack(p_top=100.0, bottom=0.5)
    rho0 = [layer.rho0 for layer in stack.layers]
    t = [layer.thickness for layer in stack.layers]
    p_int = [100.0 + G * (rho0[2] * t[2] + rho0[1] * t[1]), 100.0 + G * rho0[2] * t[2]]
    assert stack.incompressible_pressure(stack.bottom) == pytest.approx(p_int[0] + G * rho0[0] * t[0])
    for k, yi in enumerate(stack.boundaries[1:-1]):
        assert stack.incompressible_pressure(yi) == pytest.approx(p_int[k], rel=1e-15)
    y = np.linspace(stack.boundaries[1] + 0.01, stack.boundaries[2] - 0.01, 7)
    slope = np.diff(stack.incompressible_pressure(y)) / np.diff(y)
    np.testing.assert_allclose(slope, -rho0[1] * G, rtol=1e-9)


# --- (d) linear EOS vs Tait -----------------------------------------------------------------
def test_linear_and_tait_agree_to_first_order_in_gH_over_c0_squared():
    """Both give P = rho0 g d (1 + x/2 + ...), x = g d / c0^2; they first differ at
    relative order (gamma - 1)/6 x^2, so the difference falls like 1/c0^4."""
    depth, gamma = 1.8, 7.0
    y = np.array([0.0, 0.6])
    d = depth - y
    prev = None
    for c0 in (25.0, 50.0, 100.0, 200.0):
        tait = HydrostaticColumn(depth, c0=c0, gamma=gamma, eos="tait").pressure(y)
        lin = HydrostaticColumn(depth, c0=c0, eos="linear").pressure(y)
        x = G * d / c0**2
        hydro = 1000.0 * G * d
        assert np.all(np.abs(tait - lin) / hydro < 1.2 * (gamma - 1) / 6 * x**2)
        # both deviate from incompressible at first order by the same amount
        np.testing.assert_allclose((tait - hydro) / (hydro * x), 0.5, atol=1.5 * x.max() * gamma)
        np.testing.assert_allclose((lin - hydro) / (hydro * x), 0.5, atol=x.max())
        coef = (tait - lin) / (hydro * x**2)
        np.testing.assert_allclose(coef, -(gamma - 1) / 6, rtol=8 * x.max() * gamma)
        if prev is not None:
            assert np.all(np.abs(prev / (tait - lin) - 16.0) < 1.5)
        prev = tait - lin
    # gamma = 1 Tait is the linear EOS exactly
    a = HydrostaticColumn(depth, c0=7.0, gamma=1.0).pressure(y)
    b = HydrostaticColumn(depth, c0=7.0, eos="linear").pressure(y)
    np.testing.assert_allclose(a, b, rtol=1e-15)


# --- (e) p_top ------------------------------------------------------------------------------
@pytest.mark.parametrize("eos,gamma", [("tait", 7.0), ("linear", 7.0), ("tait", 1.4)])
def test_p_top_equals_the_bottom_part_of_a_deeper_column(eos, gamma):
    """The ODE is autonomous: a column of depth H under p_top is the lower part of a deeper
    column with a free surface at p = 0, cut where its pressure equals p_top."""
    depth, extra, c0 = 1.6, 0.7, 9.0
    deep = HydrostaticColumn(depth + extra, c0=c0, gamma=gamma, eos=eos)
    p1 = float(deep.pressure(depth))
    col = HydrostaticColumn(depth, c0=c0, gamma=gamma, eos=eos, p_top=p1)
    y = np.linspace(0.0, depth, 33)
    np.testing.assert_allclose(col.pressure(y), deep.pressure(y), rtol=1e-13)
    np.testing.assert_allclose(col.density(y), deep.density(y), rtol=1e-13)
    assert col.pressure(depth) == p1
    assert col.density(depth) == pytest.approx(float(col.layers[0].eos_density(p1)), rel=1e-15)
    # incompressible limit shifts exactly by p_top; the compressible one by a bit more
    free = HydrostaticColumn(depth, c0=c0, gamma=gamma, eos=eos)
    np.testing.assert_allclose(col.incompressible_pressure(y) - p1, free.incompressible_pressure(y),
                               rtol=1e-13, atol=1e-9)
    assert np.all(col.pressure(y[:-1]) - p1 > free.pressure(y[:-1]))


def test_p_top_shift_in_a_stack_and_under_tension():
    base = soft_stack()
    shifted = soft_stack(p_top=3.0e3)
    assert shifted.pressure(shifted.y_top) == 3.0e3
    assert np.all(shifted.interface_pressures() > base.interface_pressures() + 3.0e3)
    # for stiff water the shift is p_top to first order (relative correction ~ p_top / B)
    a = HydrostaticColumn(2.5, c0=1480.0)
    b = HydrostaticColumn(2.5, c0=1480.0, p_top=101325.0)
    y = np.linspace(0, 2.5, 11)
    np.testing.assert_allclose(b.pressure(y) - 101325.0, a.pressure(y), rtol=2e-4)
    # moderate tension is allowed; below -B the density would vanish
    t = HydrostaticColumn(0.5, c0=10.0, p_top=-1000.0)
    assert t.pressure(0.5) == -1000.0 and t.density(0.5) < 1000.0
    with pytest.raises(ValueError, match="p_top"):
        HydrostaticColumn(0.5, c0=10.0, p_top=-1000.0 * 10.0**2 / 7.0)


def test_bottom_offset_translates_the_solution():
    a = soft_stack(p_top=40.0, bottom=0.0)
    b = soft_stack(p_top=40.0, bottom=-2.25)
    y = np.linspace(0.0, a.y_top, 50)
    np.testing.assert_allclose(b.pressure(y - 2.25), a.pressure(y), rtol=1e-13)
    assert b.y_top == pytest.approx(a.y_top - 2.25)


# --- (f) air on water -----------------------------------------------------------------------
def test_force_of_one_metre_of_air_on_water():
    stack = HydrostaticStack(
        [Layer(0.6, 1000.0, 1480.0, 7.0), Layer(1.0, 1.29, 343.0, 1.4)], g=9.81
    )
    f = stack.force_on_layer_below(0, width=1.0)
    assert f == pytest.approx(-12.66, abs=0.01)
    assert f == pytest.approx(-1.29 * 9.81 * 1.0, rel=1e-4)  # air is barely compressed
    assert stack.force_on_layer_below(0, width=0.25) == pytest.approx(f / 4, rel=1e-15)
    assert stack.interface_pressures() == pytest.approx([-f])


def test_force_on_layer_below_indexing():
    stack = soft_stack(p_top=10.0)
    p_int = stack.interface_pressures()
    assert p_int.shape == (2,) and p_int[0] > p_int[1] > 10.0
    for k in range(2):
        assert stack.force_on_layer_below(k, 2.0) == -2.0 * p_int[k]
    for bad in (-1, 2, 0.5, True):
        with pytest.raises(ValueError, match="k"):
            stack.force_on_layer_below(bad, 1.0)
    with pytest.raises(ValueError, match="width"):
        stack.force_on_layer_below(0, 0.0)
    with pytest.raises(ValueError, match="no internal interface"):
        HydrostaticColumn(1.0, c0=20.0).force_on_layer_below(0, 1.0)


# --- (g) parameter validation ---------------------------------------------------------------
def test_bad_layer_parameters_raise_value_error_naming_them():
    with pytest.raises(ValueError, match=r"^c0 must be > 0 \(m/s\), got -1$"):
        Layer(1.0, 1000.0, -1)
    cases = [
        (dict(thickness=0.0, rho0=1.0, c0=1.0), r"thickness must be > 0 \(m\)"),
        (dict(thickness=1.0, rho0=-5.0, c0=1.0), r"rho0 must be > 0 \(kg/m\^3\)"),
        (dict(thickness=1.0, rho0=1.0, c0=float("nan")), r"c0 must be finite"),
        (dict(thickness=1.0, rho0=1.0, c0=1.0, gamma=0.5), r"gamma must be >= 1"),
        (dict(thickness=1.0, rho0=1.0, c0=1.0, eos="ideal"), r"eos must be one of"),
        (dict(thickness="thick", rho0=1.0, c0=1.0), r"thickness must be a real number"),
    ]
    for kwargs, msg in cases:
        with pytest.raises(ValueError, match=msg):
            Layer(**kwargs)


def test_bad_stack_and_column_parameters():
    water = Layer(1.0, 1000.0, 20.0)
    with pytest.raises(ValueError, match=r"g must be > 0 \(m/s\^2\)"):
        HydrostaticStack([water], g=0.0)
    with pytest.raises(ValueError, match="p_top must be finite"):
        HydrostaticStack([water], p_top=float("inf"))
    with pytest.raises(ValueError, match="bottom must be finite"):
        HydrostaticStack([water], bottom=float("nan"))
    with pytest.raises(ValueError, match="layers must be a non-empty"):
        HydrostaticStack([])
    with pytest.raises(ValueError, match=r"layers\[1\] must be a Layer"):
        HydrostaticStack([water, 1.0])
    with pytest.raises(ValueError, match=r"depth must be > 0 \(m\)"):
        HydrostaticColumn(-0.6, c0=20.0)
    with pytest.raises(ValueError, match=r"c0 must be > 0"):
        HydrostaticColumn(0.6, c0=0.0)
    with pytest.raises(ValueError, match=r"rho0 must be > 0"):
        HydrostaticColumn(0.6, -1000.0, c0=20.0)
    with pytest.raises(TypeError):
        HydrostaticColumn(0.6)  # c0 is required
    col = HydrostaticColumn(0.6, c0=20.0)
    for bad in (-0.01, 0.61, [0.1, float("nan")]):
        with pytest.raises(ValueError, match=r"y must lie in \[bottom, y_top\]"):
            col.pressure(bad)
    for name in ("depth", "c0", "gamma", "eos", "g", "p_top", "rho0"):
        assert name in HydrostaticColumn.parameters
    assert set(HydrostaticStack.parameters) == {"layers", "g", "p_top", "bottom"}
    assert set(Layer.parameters) == {"thickness", "rho0", "c0", "gamma", "eos"}


# --- evaluation API -------------------------------------------------------------------------
def test_vectorised_evaluation_and_named_fields():
    stack = soft_stack()
    y = np.linspace(0.0, stack.y_top, 12).reshape(3, 4)
    sol = stack(y)
    assert isinstance(sol, HydrostaticSolution)
    for name in HydrostaticSolution.fields:
        assert np.shape(sol[name]) == (3, 4)
    np.testing.assert_array_equal(sol.pressure, stack.pressure(y))
    np.testing.assert_array_equal(sol.density, stack.density(y))
    np.testing.assert_array_equal(sol.layer_index, stack.layer_index(y))
    assert set(sol.as_dict()) == set(HydrostaticSolution.fields)
    assert np.ndim(stack.pressure(1.0)) == 0 and isinstance(float(stack.pressure(1.0)), float)
    # layer_index: interfaces belong to the layer above, ends to the end layers
    b = stack.boundaries
    np.testing.assert_array_equal(stack.layer_index([b[0], b[1] - 1e-9, b[1], b[2], b[3]]),
                                  [0, 0, 1, 2, 2])
    # pressure decreases monotonically upwards
    yy = np.linspace(0.0, stack.y_top, 500)
    assert np.all(np.diff(stack.pressure(yy)) < 0)


def test_column_is_a_one_layer_stack():
    col = HydrostaticColumn(0.6, 1000.0, c0=24.0, gamma=7.0, g=9.81)
    stack = HydrostaticStack([Layer(0.6, 1000.0, 24.0, 7.0)], g=9.81)
    y = np.linspace(0, 0.6, 9)
    np.testing.assert_array_equal(col.pressure(y), stack.pressure(y))
    assert col.y_top == 0.6 and col.bottom == 0.0 and col.n_layers == 1
    assert col.bottom_pressure == pytest.approx(float(col.pressure(0.0)))
    assert col.interface_pressures().shape == (0,)
    assert "HydrostaticColumn(depth=0.6" in repr(col)
