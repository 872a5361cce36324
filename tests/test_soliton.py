"""Self-tests of the solitary-wave reference (references.soliton, references.soliton.exact).

Independent of SPH. Depths h = 0.1 m (the flume of CASES.md section 3) and h = 0.7185 m are used
on purpose: with h = 1 m the kappa vs kappa/h scaling mistakes are invisible.
Expensive exact solutions are cached by lru_cache in the module (solve_babenko/solve_tanaka).
"""

import inspect
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from references.soliton import collision as col
from references.soliton import exact as ex
from references.soliton import (
    AMPLITUDE_LIMITS,
    CELERITY_MODELS,
    HIGHEST_WAVE_AMPLITUDE,
    MAX_FROUDE_DUTYKH_CLAMOND,
    MCCOWAN_BREAKING_INDEX,
    THEORIES,
    GoringPiston,
    SolitaryWave,
    SolitaryWaveSolution,
    Velocity,
    runup,
    runup_byatt_smith,
    runup_fully_nonlinear,
    runup_linear,
    runup_shallow_water,
    runup_su_mirie,
)

G = 9.81
EPS = np.finfo(float).eps
DEPTHS = (0.1, 0.7185)


def fd4(f, x, d):
    """Fourth-order central difference of f at x with step d (error d^4 f^(5)/30)."""
    return (f(x - 2 * d) - 8 * f(x - d) + 8 * f(x + d) - f(x + 2 * d)) / (12 * d)


# =====================================================================================
# construction, validation, named fields
# =====================================================================================
@pytest.mark.parametrize("theory", THEORIES)
def test_invalid_amplitudes_raise_with_the_range(theory):
    h = 0.1
    limit = AMPLITUDE_LIMITS[theory]
    for a in (0.0, -0.01, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="a must be"):
            SolitaryWave(a, h, theory=theory)
    with pytest.raises(ValueError, match=rf"a/h must be in \(0, {limit:g}\]"):
        SolitaryWave(1.02 * limit * h, h, theory=theory)
    SolitaryWave(0.5 * limit * h, h, theory=theory)  # inside: fine


def test_invalid_parameters_name_the_parameter():
    with pytest.raises(ValueError, match="h must be > 0"):
        SolitaryWave(0.01, 0.0)
    with pytest.raises(ValueError, match="g must be > 0"):
        SolitaryWave(0.01, 0.1, g=-9.81)
    with pytest.raises(ValueError, match="theory must be one of"):
        SolitaryWave(0.01, 0.1, theory="cnoidal")
    with pytest.raises(ValueError, match="celerity_model must be one of"):
        SolitaryWave(0.01, 0.1, celerity_model="fast")
    with pytest.raises(ValueError, match="celerity_model applies"):
        SolitaryWave(0.01, 0.1, theory="grimshaw", celerity_model="laitone")
    with pytest.raises(ValueError, match="solver applies"):
        SolitaryWave(0.01, 0.1, theory="first", solver="tanaka")
    with pytest.raises(ValueError, match="y must be >= 0"):
        SolitaryWave(0.01, 0.1).velocity(0.0, -0.01)


def test_declared_parameters_and_defaults_match_the_signature():
    for cls in (SolitaryWave, GoringPiston):
        sig = inspect.signature(cls.__init__)
        names = [p for p in sig.parameters if p != "self"]
        assert set(cls.parameters) == set(names)
        for name, default in cls.defaults.items():
            assert sig.parameters[name].default == default


def test_named_fields():
    w = SolitaryWave(0.03, 0.1, theory="grimshaw")
    x = np.linspace(-1, 1, 11)
    sol = w(x, t=0.2)
    assert isinstance(sol, SolitaryWaveSolution)
    assert set(sol.as_dict()) == set(SolitaryWaveSolution.fields)
    np.testing.assert_array_equal(sol["elevation"], w.elevation(x, 0.2))
    np.testing.assert_array_equal(sol.y, 0.1 + sol.elevation)  # default: on the surface
    vel = w.velocity(x, 0.05, 0.2)
    assert isinstance(vel, Velocity)
    u, v = vel
    assert u.shape == v.shape == x.shape
    assert np.ndim(w.elevation(0.3)) == 0
    with pytest.raises(KeyError):
        sol["pressure"]


# =====================================================================================
# first order, celerities, scaling with h
# =====================================================================================
@pytest.mark.parametrize("h", DEPTHS)
def test_first_order_against_the_hand_written_formula(h):
    """eta = a sech^2(sqrt(3a/(4h^3)) (x - x0 - c t)), c = sqrt(g(h+a)), typed independently."""
    a = 0.3 * h
    w = SolitaryWave(a, h, x0=0.37)
    t = 0.41
    x = np.linspace(-20 * h, 20 * h, 401)
    c = math.sqrt(G * (h + a))
    ref = a / np.cosh(math.sqrt(3 * a / (4 * h**3)) * (x - 0.37 - c * t)) ** 2
    np.testing.assert_allclose(w.elevation(x, t), ref, rtol=1e-14, atol=1e-16 * a)
    assert w.celerity == pytest.approx(c, rel=1e-15)
    ray = SolitaryWave(a, h, theory="rayleigh")
    assert ray.k == pytest.approx(math.sqrt(3 * a / (4 * h**2 * (h + a))), rel=1e-15)
    # half height at the half-width arccosh(sqrt 2)/k
    xh = 0.37 + c * t + math.acosh(math.sqrt(2.0)) / math.sqrt(3 * a / (4 * h**3))
    assert w.elevation(xh, t) == pytest.approx(0.5 * a, rel=1e-13)


@pytest.mark.parametrize("theory", THEORIES)
def test_dimensionless_invariance_between_depths(theory):
    """Same a/h at h = 0.1 and 0.7185: eta/h, u/sqrt(gh) as functions of x/h, y/h and
    t sqrt(g/h) must coincide; a kappa-vs-kappa/h slip breaks this by a factor ~7."""
    eps = 0.3
    Xd = np.linspace(-8, 8, 33)
    Yd = np.linspace(0.0, 1.0, 5)
    Td = 0.7
    res = []
    for h in DEPTHS:
        w = SolitaryWave(eps * h, h, theory=theory, x0=0.5 * h)
        t = Td * math.sqrt(h / G)
        eta = w.elevation(Xd * h, t) / h
        XX, YY = np.meshgrid(Xd * h, Yd)
        eta_grid = np.interp(XX.ravel(), Xd * h, eta * h).reshape(XX.shape)
        YY = YY * (h + eta_grid)  # inside the fluid
        u, v = w.velocity(XX, YY, t)
        sq = math.sqrt(G * h)
        res.append((eta, u / sq, v / sq, w.froude, w.mass / h**2))
    for k in range(3):
        np.testing.assert_allclose(res[0][k], res[1][k], rtol=0, atol=1e-11)
    assert res[0][3] == pytest.approx(res[1][3], rel=1e-14)
    assert res[0][4] == pytest.approx(res[1][4], rel=1e-12)


@pytest.mark.parametrize("theory", THEORIES)
@pytest.mark.parametrize("h", DEPTHS)
def test_crest_moves_at_the_celerity(theory, h):
    a = 0.25 * h
    w = SolitaryWave(a, h, theory=theory, x0=-0.2)
    for t in (0.0, 0.37, 1.9):
        xc = w.crest_position(t)
        assert xc == pytest.approx(-0.2 + w.celerity * t, rel=1e-15)
        assert w.elevation(xc, t) == pytest.approx(a, rel=1e-12)
        d = 1e-3 * h  # the crest is a maximum
        assert w.elevation(xc - d, t) < a and w.elevation(xc + d, t) < a


def test_celerity_models():
    h = 0.1
    for eps in (0.05, 0.2, 0.4):
        b = SolitaryWave(eps * h, h, celerity_model="boussinesq").froude
        la = SolitaryWave(eps * h, h, celerity_model="laitone").froude
        kd = SolitaryWave(eps * h, h, celerity_model="kdv").froude
        assert b == pytest.approx(math.sqrt(1 + eps), rel=1e-15)
        assert la == pytest.approx(1 + eps / 2 - 3 * eps**2 / 20, rel=1e-15)
        assert kd == pytest.approx(1 + eps / 2, rel=1e-15)
    # sqrt(1+e) - (1 + e/2 - 3e^2/20) = e^2/40 + O(e^3): the two agree to second order
    e = 1e-3
    d = math.sqrt(1 + e) - (1 + e / 2 - 3 * e**2 / 20)
    assert d / e**2 == pytest.approx(1 / 40, rel=5e-2)
    assert set(CELERITY_MODELS) == {"boussinesq", "laitone", "kdv"}


@pytest.mark.parametrize("theory", ["first", "rayleigh"])
def test_first_order_velocity_conserves_mass_and_is_kinematic(theory):
    """u = c eta/(h+eta), v = -y dU/dx: zero divergence and v = eta_t + u eta_x on the surface."""
    h = 0.7185
    w = SolitaryWave(0.2 * h, h, theory=theory)
    x = np.linspace(-4 * h, 4 * h, 41)
    t = 0.0
    d = 1e-4 * h
    eta = w.elevation(x, t)
    ys = h + eta
    u, v = w.velocity(x, ys, t)
    eta_x = fd4(lambda xx: w.elevation(xx, t), x, d)
    eta_t = fd4(lambda tt: w.elevation(x, tt), t, d / w.celerity)
    np.testing.assert_allclose(v, eta_t + u * eta_x, rtol=0, atol=1e-11 * w.celerity)
    y = 0.6 * h
    div = (fd4(lambda xx: w.velocity(xx, y, t).u, x, d)
           + fd4(lambda yy: w.velocity(x, yy, t).v, y, d))
    assert np.max(np.abs(div)) < 1e-10 * w.celerity / h
    np.testing.assert_allclose(u, w.depth_averaged_velocity(x, t), rtol=1e-15)


# =====================================================================================
# Grimshaw third order
# =====================================================================================
def _grimshaw_defects(eps):
    """Max |div| and |curl| of the Grimshaw field (units sqrt(gh)/h), h = 0.7185."""
    h = 0.7185
    w = SolitaryWave(eps * h, h, theory="grimshaw")
    X = np.linspace(-3, 3, 25) / w.alpha * h
    Y = np.linspace(0.1, 1.0, 7) * h
    XX, YY = np.meshgrid(X, Y)
    d = 1e-3 * h
    ux = fd4(lambda q: w.velocity(q, YY).u, XX, d)
    vy = fd4(lambda q: w.velocity(XX, q).v, YY, d)
    uy = fd4(lambda q: w.velocity(XX, q).u, YY, d)
    vx = fd4(lambda q: w.velocity(q, YY).v, XX, d)
    sc = math.sqrt(G * h) / h
    return np.max(np.abs(ux + vy)) / sc, np.max(np.abs(uy - vx)) / sc


def test_grimshaw_field_is_solenoidal_and_irrotational_to_its_order():
    """Truncation at eps^3 leaves u wrong by O(eps^4) and v by O(eps^4.5); d/dx brings
    eps^0.5 (the wave length is h/alpha), d/dy nothing. So the divergence of a correct field
    is O(eps^4.5) and its vorticity O(eps^4). A wrong eps^3 coefficient (the REEF3D slip)
    would leave O(eps^3.5) and O(eps^3). Observed orders over eps = 0.02 -> 0.04 -> 0.08."""
    d = [_grimshaw_defects(e) for e in (0.02, 0.04, 0.08)]
    div_orders = [math.log2(d[i + 1][0] / d[i][0]) for i in range(2)]
    curl_orders = [math.log2(d[i + 1][1] / d[i][1]) for i in range(2)]
    assert min(div_orders) > 4.2, div_orders
    assert min(curl_orders) > 3.7, curl_orders
    assert d[0][0] < 1e-7 and d[0][1] < 2e-6


def test_grimshaw_depth_average_matches_mass_flux_to_fourth_order():
    """int_0^{h+eta} u dy / (h+eta) = c eta/(h+eta) + O(eps^4)."""
    h = 0.1
    xg, wg = np.polynomial.legendre.leggauss(12)
    errs = []
    for eps in (0.025, 0.05, 0.1):
        w = SolitaryWave(eps * h, h, theory="grimshaw")
        x = np.linspace(0, 3, 13) / w.alpha * h
        eta = w.elevation(x)
        Ubar = np.empty_like(x)
        for i, (xx, ee) in enumerate(zip(x, eta)):
            y = 0.5 * (h + ee) * (xg + 1)
            Ubar[i] = 0.5 * np.sum(wg * w.velocity(np.full_like(y, xx), y).u)
        errs.append(np.max(np.abs(Ubar - w.depth_averaged_velocity(x))) / math.sqrt(G * h))
    orders = [math.log2(errs[i + 1] / errs[i]) for i in range(2)]
    assert min(orders) > 3.7, orders


def test_grimshaw_crest_and_mass():
    h = 0.7185
    w = SolitaryWave(0.4 * h, h, theory="grimshaw")
    assert w.elevation(0.0) == pytest.approx(0.4 * h, rel=1e-15)  # eps^2, eps^3 terms vanish at s=0
    # the closed-form volume equals quadrature of the profile
    from scipy.integrate import quad
    m = 2 * quad(lambda s: float(w.profile(s)), 0, 60 * h, epsabs=0, epsrel=1e-13, limit=200)[0]
    assert w.mass == pytest.approx(m, rel=1e-11)
    s = np.linspace(-5 * h, 5 * h, 21)
    np.testing.assert_allclose(w.profile_slope(s), fd4(w.profile, s, 1e-4 * h), rtol=0, atol=1e-10)


# =====================================================================================
# exact wave: the two solvers, published values, convergence of the theories
# =====================================================================================
def test_babenko_solution_is_converged():
    for eps in (0.1, 0.5, 0.75):
        b = ex.solve_babenko(eps)
        assert b.increment < 1e-14
        assert b.residual < 1e-12
        assert b.spectral_tail < 1e-14
        assert b.eta[b.n // 2] == pytest.approx(eps, rel=1e-15)
        assert abs(b.eta[0]) < 1e-15 * eps  # domain long enough: the tail is at round-off
        assert 0 < b.froude**2 - 1 < eps
        Q = b.cumulative_volume()  # int_0^x eta dx: odd, tends to M/2
        assert Q[-1] == pytest.approx(0.5 * b.mass, rel=1e-13)
        assert Q[b.n // 2 + 50] == pytest.approx(-Q[b.n // 2 - 50], rel=1e-13)


@pytest.mark.parametrize("eps,n", [(0.1, 8192), (0.4, 8192), (0.7, 16384)])
def test_babenko_and_tanaka_agree(eps, n):
    """Two independent algorithms (conformal Babenko equation vs log-hodograph Bernoulli
    iteration): F to 1e-12, and Tanaka's amplitude from its geometry equals the one from
    the crest Bernoulli relation (an internal consistency check of its own)."""
    b = ex.solve_babenko(eps)
    t = ex.solve_tanaka(eps=eps, n=n)
    assert abs(t.eps - eps) < 1e-12
    assert abs(t.eps_bernoulli - t.eps) < 1e-12
    assert abs(t.froude - b.froude) < 1e-12
    # Starr / Longuet-Higgins identity (F^2 - 1) M = 3 V, not used by the Tanaka iteration
    q = np.exp(t.tau)
    dxdphi = np.cos(t.theta) / q
    dphi = 2 * t.half_length / t.n
    M = np.sum(t.eta * dxdphi) * dphi
    V = 0.5 * np.sum(t.eta**2 * dxdphi) * dphi
    assert (t.froude**2 - 1) * M == pytest.approx(3 * V, rel=1e-11)
    assert M == pytest.approx(b.mass, rel=1e-11)


def test_exact_profiles_and_surface_velocity_agree_between_solvers():
    h = 0.7185
    a = 0.4 * h
    wb = SolitaryWave(a, h, theory="exact")
    wt = SolitaryWave(a, h, theory="exact", solver="tanaka")
    x = np.linspace(-12 * h, 12 * h, 301)
    np.testing.assert_allclose(wb.elevation(x, 0.3), wt.elevation(x, 0.3), rtol=0, atol=1e-11 * a)
    assert wb.celerity == pytest.approx(wt.celerity, rel=1e-12)
    # Tanaka's surface velocities (from q, theta) vs Babenko's conformal interior field
    t = ex.solve_tanaka(eps=0.4, n=16384)
    sel = slice(t.n // 2 - 600, t.n // 2 + 600, 25)
    u, v = ex.solve_babenko(0.4).velocity(t.x[sel], t.eta[sel])
    np.testing.assert_allclose(u, t.surface_u[sel], rtol=0, atol=1e-11)
    np.testing.assert_allclose(v, t.surface_v[sel], rtol=0, atol=1e-11)
    with pytest.raises(NotImplementedError):
        wt.velocity(0.0, 0.5 * h)


def test_exact_interior_velocity_against_independent_checks():
    """(i) on the surface it equals the closed-form surface velocity; (ii) its depth average
    is the exact mass flux c eta/(h+eta); (iii) under the crest and on the bed it equals
    Tanaka's analytic continuation (different solver, different formula)."""
    eps = 0.6
    b = ex.solve_babenko(eps)
    idx = np.arange(b.n // 2 - 400, b.n // 2 + 400, 9)
    u, v = b.velocity(b.x[idx], b.eta[idx])
    np.testing.assert_allclose(u, b.surface_u[idx], rtol=0, atol=1e-12)
    np.testing.assert_allclose(v, b.surface_v[idx], rtol=0, atol=1e-12)
    h = 0.1
    w = SolitaryWave(eps * h, h, theory="exact")
    xg, wg = np.polynomial.legendre.leggauss(40)
    x = np.array([0.0, 0.04, 0.1, 0.25])
    eta = w.elevation(x)
    for xx, ee in zip(x, eta):
        y = 0.5 * (h + ee) * (xg + 1)
        ubar = 0.5 * np.sum(wg * w.velocity(np.full_like(y, xx), y).u)
        assert ubar == pytest.approx(float(w.depth_averaged_velocity(xx)), abs=1e-12 * w.celerity)
    t = ex.solve_tanaka(eps=eps, n=16384)
    yc, uc = t.crest_line()
    u2, v2 = b.velocity(np.zeros_like(yc), yc)
    np.testing.assert_allclose(u2, uc, rtol=0, atol=1e-11)
    assert np.max(np.abs(v2)) < 1e-14
    xb, ub = t.bed_line()
    sel = slice(t.n // 2 - 400, t.n // 2 + 400, 20)
    u3, v3 = b.velocity(xb[sel], -np.ones(xb[sel].size))
    np.testing.assert_allclose(u3, ub[sel], rtol=0, atol=1e-11)
    assert np.max(np.abs(v3)) < 1e-14
    # Bernoulli pressure: zero on the surface, hydrostatic far from the wave
    np.testing.assert_allclose(b.pressure(b.x[idx], b.eta[idx]), 0.0, atol=1e-11)
    far = b.x[10]
    assert b.pressure(far, -0.5) == pytest.approx(0.5, abs=1e-14)


def test_exact_pressure_in_dimensional_units():
    """Hydrostatic far away, zero on the surface, and Bernoulli's law of the lab frame
    p = rho (c u - |u|^2/2 - g (y - h)) (phi_t = -c u for a wave of permanent form)."""
    h, rho = 0.7185, 1000.0
    w = SolitaryWave(0.45 * h, h, theory="exact", x0=0.3)
    t = 0.2
    far = 0.3 + w.celerity * t - 80 * h
    assert w.pressure(far, 0.0, t) == pytest.approx(rho * G * h, rel=1e-13)
    x = 0.3 + w.celerity * t + np.linspace(-3, 3, 13) * h
    p_surf = w.pressure(x, h + w.elevation(x, t), t)
    np.testing.assert_allclose(p_surf, 0.0, atol=1e-10 * rho * G * h)
    y = np.linspace(0.0, 1.0, 9) * h
    XX, YY = np.meshgrid(x, y)
    u, v = w.velocity(XX, YY, t)
    bern = rho * (w.celerity * u - 0.5 * (u**2 + v**2) - G * (YY - h))
    np.testing.assert_allclose(w.pressure(XX, YY, t), bern, rtol=0, atol=1e-10 * rho * G * h)
    with pytest.raises(NotImplementedError):
        SolitaryWave(0.1, 1.0).pressure(0.0, 0.5)


def test_exact_points_above_the_surface_are_evaluated_on_it():
    h = 0.1
    w = SolitaryWave(0.03, h, theory="exact")
    x = np.array([-0.05, 0.0, 0.07])
    on = w.surface_velocity(x)
    above = w.velocity(x, h + w.elevation(x) + 0.01 * h)
    np.testing.assert_allclose(above.u, on.u, atol=1e-14)
    np.testing.assert_allclose(above.v, on.v, atol=1e-14)
    # beyond the computed window (|x| > ~50 h) the wave is below 1e-17 a: fluid at rest
    far = w.velocity(np.array([-60.0, 60.0]), 0.05)
    assert np.all(far.u == 0) and np.all(far.v == 0)
    assert w.elevation(60.0) == 0.0 and w.volume(60.0) == pytest.approx(0.5 * w.mass, rel=1e-15)


def test_maximum_froude_number_matches_dutykh_clamond():
    """Published: the solitary-wave Froude number has a maximum 1.29421 (Dutykh & Clamond's
    Babenko scripts accept '1 < Fr <= 1.29421', for 'amplitude/depth ratio less than 0.796').
    A parabola through three exact solutions around it must reproduce both numbers."""
    eps = np.array([0.790, 0.795, 0.800])
    F = np.array([ex.solve_babenko(e).froude for e in eps])
    c = np.polyfit(eps, F, 2)
    e_max = -c[1] / (2 * c[0])
    F_max = np.polyval(c, e_max)
    assert abs(F_max - MAX_FROUDE_DUTYKH_CLAMOND) < 5e-6
    assert 0.79 < e_max < 0.80
    assert F[1] > F[0] and F[1] > F[2]  # F(a/h) has turned over before the highest wave


def test_solvers_agree_near_the_highest_wave():
    """a/h = 0.8 (96 % of the highest wave): Babenko refines itself to N = 2^16; Tanaka's
    uniform grid needs 2^15 points; then F and a agree to 1e-13."""
    b = ex.solve_babenko(0.8)
    assert b.n >= 2**15 and b.spectral_tail < 1e-14
    t = ex.solve_tanaka(eps=0.8, n=32768)
    assert abs(t.froude - b.froude) < 1e-13
    assert abs(t.eps_bernoulli - t.eps) < 1e-12
    assert b.froude == pytest.approx(1.2941565, abs=1e-7)  # just past the maximum of F


def test_theories_converge_to_the_exact_wave_as_amplitude_vanishes():
    """F^2: Grimshaw's series (1 + e - e^2/20 - 3e^3/70) must agree with the exact wave to
    O(e^4) -- a published-coefficient check; the Boussinesq sqrt(1 + e) only to O(e^2).
    Profiles: first order O(e) relative, Grimshaw O(e^3)."""
    es = (0.01, 0.02, 0.04)
    rem4 = []
    for e in es:
        F2 = ex.solve_babenko(e).froude ** 2
        rem4.append((F2 - ex.grimshaw_froude2(e)) / e**4)
        assert abs(F2 - (1 + e)) / e**2 == pytest.approx(1 / 20, rel=0.2)
    # the e^4 remainder has a finite limit (Fenton's c4 ~ -0.0343, not asserted beyond this)
    assert all(-0.05 < r < -0.02 for r in rem4)
    assert abs(rem4[0] - rem4[1]) < 0.1 * abs(rem4[0])
    h = 0.7185
    errs = {"first": [], "rayleigh": [], "grimshaw": []}
    for e in (0.02, 0.04):
        wx = SolitaryWave(e * h, h, theory="exact")
        x = np.linspace(-6, 6, 121) * h / math.sqrt(e)
        ref = wx.elevation(x)
        for th in errs:
            eta = SolitaryWave(e * h, h, theory=th).elevation(x)
            errs[th].append(np.max(np.abs(eta - ref)) / (e * h))
    order = {th: math.log2(v[1] / v[0]) for th, v in errs.items()}
    assert 0.8 < order["first"] < 1.3
    assert 0.8 < order["rayleigh"] < 1.3
    assert order["grimshaw"] > 2.7
    assert errs["grimshaw"][0] < 1e-5


def test_exact_solver_rejects_amplitudes_beyond_its_range():
    with pytest.raises(ValueError, match=r"\(0, 0.8\]"):
        ex.solve_babenko(0.81)
    with pytest.raises(ValueError, match=r"\(0, 0.8\]"):
        ex.solve_tanaka(eps=0.81)
    with pytest.raises(ValueError, match="exactly one"):
        ex.solve_tanaka()


def test_exact_crest_is_not_breaking_but_approaches_it():
    """Crest particle speed over c = 1 - q_c (q_c: crest speed in the wave frame) stays
    below 1 (no kinematic breaking) and rises with a/h; omega = 1 - q_c^2 = 2 eps/F^2."""
    prev = 0.0
    for e in (0.3, 0.6, 0.75):
        b = ex.solve_babenko(e)
        ratio = b.surface_u[b.n // 2] / b.froude
        qc = 1 - ratio
        assert 1 - qc**2 == pytest.approx(2 * e / b.froude**2, rel=1e-12)
        assert prev < ratio < 1
        prev = ratio
    assert MCCOWAN_BREAKING_INDEX < ex.EXACT_MAX_AMPLITUDE < HIGHEST_WAVE_AMPLITUDE


# =====================================================================================
# Goring piston
# =====================================================================================
@pytest.mark.parametrize("h", DEPTHS)
@pytest.mark.parametrize("theory", ["first", "rayleigh"])
def test_goring_newton_residual_of_the_implicit_law(h, theory):
    """x_b = a/(kh) [tanh(k (c t - x_b - lambda)) + tanh(k lambda)] to round-off."""
    a = 0.3 * h
    w = SolitaryWave(a, h, theory=theory)
    p = GoringPiston(w)
    k, c, lam = w.k, w.celerity, p.shift
    t = np.linspace(0, 1.3 * p.duration, 2001)
    for X in (p.position(t), np.array([p.position(float(tt)) for tt in t])):
        res = X - a / (k * h) * (np.tanh(k * (c * t - X - lam)) + np.tanh(k * lam))
        assert np.max(np.abs(res)) <= 8 * EPS * p.stroke


@pytest.mark.parametrize("h", DEPTHS)
def test_goring_stroke_duration_and_end_position(h):
    a = 0.3 * h
    w = SolitaryWave(a, h)
    p = GoringPiston(w)
    assert p.k_lambda == 3.8
    assert p.stroke == pytest.approx(math.sqrt(16 * a * h / 3), rel=1e-14)  # 2a/(kh)
    k, c = math.sqrt(3 * a / (4 * h**3)), math.sqrt(G * (h + a))
    assert p.duration == pytest.approx(2 * (3.8 + a / h) / (k * c), rel=1e-14)
    tsym = 2 * (3.8 + a / h * math.tanh(3.8)) / (k * c)
    assert p.symmetric_time == pytest.approx(tsym, rel=1e-14)
    assert p.position(tsym) == pytest.approx(p.stroke * math.tanh(3.8), rel=1e-13)
    assert p.displacement_at_symmetric_time == pytest.approx(p.stroke * math.tanh(3.8), rel=1e-14)
    # at the conventional duration the paddle is within V dT of that (V ~ 0.002 c a/h there)
    assert p.position(p.duration) == pytest.approx(p.stroke * math.tanh(3.8), rel=1e-6)
    assert p.final_position == pytest.approx(0.5 * p.stroke * (1 + math.tanh(3.8)), rel=1e-14)
    assert p.position(1e6 * p.duration) == pytest.approx(p.final_position, rel=1e-14)
    r = GoringPiston(SolitaryWave(a, h, theory="rayleigh"))
    assert r.stroke == pytest.approx(math.sqrt(16 * a * (h + a) / 3), rel=1e-14)


def test_goring_notes_checkpoint_h_1m():
    """h = 1 m, a = 0.3 m: S = 1.264911 m, T = 4.840792 s, X(T) = 1.263646 m (project notes)."""
    p = GoringPiston(SolitaryWave(0.3, 1.0))
    assert p.stroke == pytest.approx(1.264911, abs=1e-6)
    assert p.duration == pytest.approx(4.840792, abs=1e-6)
    assert p.position(p.duration) == pytest.approx(1.263646, abs=1e-6)


def test_goring_start_shift_options():
    w = SolitaryWave(0.03, 0.1)
    p2 = GoringPiston(w, start_ratio=0.002)
    assert p2.k_lambda == pytest.approx(math.acosh(1 / math.sqrt(0.002)), rel=1e-13)  # 3.79995
    p1 = GoringPiston(w, start_ratio=0.001)
    assert p1.k_lambda == pytest.approx(math.acosh(math.sqrt(1000.0)), rel=1e-13)  # 4.15
    assert GoringPiston(w).start_ratio == pytest.approx(1 / math.cosh(3.8) ** 2, rel=1e-14)
    assert GoringPiston(w, k_lambda=4.15).shift == pytest.approx(4.15 / w.k, rel=1e-15)
    with pytest.raises(ValueError, match="at most one"):
        GoringPiston(w, k_lambda=3.8, start_ratio=0.001)
    with pytest.raises(ValueError, match="start_ratio must be < 1"):
        GoringPiston(w, start_ratio=1.5)
    with pytest.raises(ValueError, match="k_lambda must be > 0"):
        GoringPiston(w, k_lambda=-1)
    with pytest.raises(ValueError, match="wave must be a SolitaryWave"):
        GoringPiston("wave")
    # exact wave: the start ratio is reached exactly
    pe = GoringPiston(SolitaryWave(0.03, 0.1, theory="exact"), start_ratio=0.001)
    assert pe.wave.profile(pe.shift) == pytest.approx(0.001 * 0.03, rel=1e-9)


@pytest.mark.parametrize("theory", THEORIES)
def test_goring_speed_and_acceleration_against_finite_differences(theory):
    """Analytic speed/acceleration vs 4th-order central differences of the position
    (step dt: truncation ~ dt^4 |X^(5)|/30, here < 1e-9 relative; round-off ~ eps S/dt)."""
    h = 0.7185
    p = GoringPiston(SolitaryWave(0.35 * h, h, theory=theory), t_start=0.2, x_start=-0.1)
    t = np.linspace(0.25, 0.2 + 1.2 * p.duration, 301)
    dt = 1e-3 * p.duration / 10
    V = p.speed(t)
    A = p.accel(t)
    Vmax, Amax = np.max(np.abs(V)), np.max(np.abs(A))
    tol = 1e-8 if theory != "exact" else 2e-7  # exact: spline of spectral nodes
    np.testing.assert_allclose(fd4(p.position, t, dt), V, rtol=0, atol=tol * Vmax)
    np.testing.assert_allclose(fd4(p.speed, t, dt), A, rtol=0, atol=tol * Amax * 10)
    # the paddle moves with the depth-averaged velocity of the target wave (Goring's law)
    tw = p.target_wave()
    np.testing.assert_allclose(V, tw.depth_averaged_velocity(p.position(t), t), rtol=1e-12,
                               atol=1e-15)


def test_goring_scalar_and_array_paths_agree_and_rest_before_start():
    w = SolitaryWave(0.05, 0.1, theory="grimshaw")
    p = GoringPiston(w, t_start=0.5)
    t = np.linspace(-0.2, 0.5 + 1.5 * p.duration, 157)
    arr = p.state(t)
    sca = np.array([tuple(p.state(float(tt))) for tt in t[::-1]])[::-1]  # backwards, too
    np.testing.assert_allclose(sca[:, 0], arr.position, rtol=0, atol=4 * EPS * p.stroke)
    np.testing.assert_allclose(sca[:, 1], arr.speed, rtol=1e-13, atol=1e-16)
    np.testing.assert_allclose(sca[:, 2], arr.accel, rtol=1e-12, atol=1e-14)
    rest = t <= 0.5
    assert np.all(arr.position[rest] == 0) and np.all(arr.speed[rest] == 0)
    assert p.position(0.5) == 0.0 and p.speed(0.3) == 0.0 and p.accel(0.1) == 0.0


@pytest.mark.parametrize("theory", ["first", "grimshaw"])
def test_goring_paddle_is_a_function_of_time_alone(theory):
    """The same instant gives the same bits whatever was asked before: a run resumed from a checkpoint
    evaluates the paddle exactly as the uninterrupted run did (a warm-started Newton did not)."""
    w = SolitaryWave(0.05, 0.1, theory=theory)
    t = np.linspace(0.01, 1.2 * GoringPiston(w).duration, 41)
    walked = GoringPiston(w)
    for tt in np.arange(0.0, t[-1], 3.3e-4):   # a run's history of instants
        walked.position(float(tt))
    for tt in t:
        fresh = GoringPiston(w)
        assert tuple(walked.state(float(tt))) == tuple(fresh.state(float(tt))), tt


@pytest.mark.parametrize("theory", ["grimshaw", "exact"])
def test_higher_order_paddle_against_ode_integration(theory):
    """Goring's method for the higher-order wave: the closed-form quadrature vs a DOP853
    integration (rtol 1e-12) of dX/dt = U(X, t) with U the target wave's depth-averaged velocity."""
    h = 0.1
    w = SolitaryWave(0.05, h, theory=theory)
    p = GoringPiston(w, start_ratio=0.001)
    tw = p.target_wave()
    T = 1.2 * p.duration
    sol = solve_ivp(lambda t, X: [float(tw.depth_averaged_velocity(X[0], t))], (0, T), [0.0],
                    method="DOP853", rtol=1e-12, atol=1e-14, dense_output=True)
    t = np.linspace(0, T, 200)
    np.testing.assert_allclose(p.position(t), sol.sol(t)[0], rtol=0, atol=1e-10)
    # its stroke is the wave's volume over h; it differs from first order by O(eps)
    assert p.stroke == pytest.approx(w.mass / h, rel=1e-14)
    S1 = GoringPiston(SolitaryWave(0.05, h)).stroke
    assert 0 < abs(p.stroke - S1) / S1 < 0.2


# =====================================================================================
# run-up on a vertical wall
# =====================================================================================
def test_runup_formulas():
    h = 0.1
    a = np.array([0.01, 0.03, 0.05])
    e = a / h
    np.testing.assert_allclose(runup_linear(a, h), 2 * a, rtol=1e-15)
    np.testing.assert_allclose(runup_byatt_smith(a, h), h * (2 * e + e**2 / 2), rtol=1e-15)
    su = h * (2 * e + e**2 / 2 + 0.75 * e**3)
    np.testing.assert_allclose(runup_su_mirie(a, h), su, rtol=1e-15)
    assert runup(0.03, h, "su_mirie") == runup_su_mirie(0.03, h)
    assert runup_su_mirie(0.03, h) > runup_byatt_smith(0.03, h) > runup_linear(0.03, h)
    # shallow water: same eps and eps^2 terms as the dispersive series, eps^3 = -1/4
    for ee in (1e-3, 2e-3):
        r = runup_shallow_water(ee, 1.0)
        assert (r - 2 * ee - ee**2 / 2) / ee**3 == pytest.approx(-0.25, rel=1e-2)
    with pytest.raises(ValueError, match=r"a/h must be in \(0, 0.8332\]"):
        runup_su_mirie(0.09, h)
    with pytest.raises(ValueError, match="theory must be one of"):
        runup(0.01, h, "power_chwang")


# --- fully nonlinear run-up: head-on collision of two exact waves -------------------------
def test_collision_runup_reproduces_the_weakly_nonlinear_series():
    """R/h = 2 eps + eps^2/2 + c3 eps^3 + ...: the computed c3(eps) = (R/h - 2eps - eps^2/2)/eps^3
    is positive, ~0.55 at eps = 0.1 and ~0.62 at 0.05, rising toward Su & Mirie's 3/4 as
    eps -> 0 (a non-dispersive wave gives -1/4, a missing eps^2 term would give ~ -5 or +5);
    Su & Mirie's series is then within 0.1 % at eps = 0.1, as the notes' independent
    computation found."""
    c3 = {}
    for eps in (0.05, 0.1):
        r = col.head_on_collision(eps)
        assert r.error_estimate < 1e-6
        assert abs(r.energy_drift) < 1e-7 and abs(r.mass_drift) < 1e-8
        assert r.spectral_tail < 1e-8
        c3[eps] = (r.runup - 2 * eps - eps**2 / 2) / eps**3
        # the maximum occurs when the crests would have met the wall
        assert r.t_max == pytest.approx(r.half_separation / ex.solve_babenko(eps).froude, rel=0.05)
    assert 0.5 < c3[0.1] < c3[0.05] < 0.75
    R = col.head_on_collision(0.1).runup
    su = runup_su_mirie(0.1, 1.0)
    assert 0.0 < (su - R) / R < 1e-3
    assert R > runup_byatt_smith(0.1, 1.0) > runup_linear(0.1, 1.0)


def test_collision_time_stepping_is_fourth_order():
    """RK4: the run-up changes by ~16x less at each halving of dt (grid fixed: dt = 0.4,
    0.2, 0.1 at eps = 0.05, all well inside the stability limit 2/omega_max = 0.86)."""
    r = col.head_on_collision(0.05)
    X0 = r.half_separation
    R = [col._run(0.05, r.n, dt, X0)[0] for dt in (2 * r.dt, r.dt, r.dt / 2)]  # 2 cached
    ratio = (R[0] - R[1]) / (R[1] - R[2])
    assert 12 < ratio < 20
    # Richardson from the coarser pair (2dt, dt) agrees with the reported value within
    # twice the reported error estimate (|R(dt/2) - R(dt)|/15, ~4e-8 here)
    assert abs(R[1] + (R[1] - R[0]) / 15 - r.runup) < 2 * r.error_estimate


def test_collision_dimensional_wrapper_and_validation():
    h = 0.7185
    assert runup_fully_nonlinear(0.05 * h, h) == pytest.approx(h * col.head_on_collision(0.05).runup,
                                                               rel=1e-14)
    assert runup(0.05 * h, h, "fully_nonlinear") == runup_fully_nonlinear(0.05 * h, h)
    with pytest.raises(ValueError, match=r"\(0, 0.4\]"):
        col.head_on_collision(0.5)
    with pytest.raises(ValueError, match="power of two"):
        col.head_on_collision(0.1, n=1000)
    with pytest.raises(ValueError, match="RK4 stability"):
        col.head_on_collision(0.1, dt=5.0)
