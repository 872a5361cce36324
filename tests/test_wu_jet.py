"""Self-tests of Wu's self-similar liquid-wedge reference (references.wu.jet), independent of SPH.

Every solution here is computed from scratch into a private cache directory, so the tests prove
the solver rather than a stored file. Tests marked ``slow`` (80 and 85 deg, resolution ladders up
to 4) take several minutes; they run only with ``SPHBENCH_RUN_SLOW=1``.
"""

import json
import math
import os

import numpy as np
import pytest

from references.wu import bem as wu_bem

from references.wu import solver as wu_solver
from references.wu.jet import ALPHA_RANGE, Jet, Peak, WuJet, WuJetSolution, cache_dir, clear_cache

slow = pytest.mark.skipif(not os.environ.get("SPHBENCH_RUN_SLOW"), reason="slow (minutes): set SPHBENCH_RUN_SLOW=1")


@pytest.fixture(scope="module", autouse=True)
def private_cache(tmp_path_factory):
    mp = pytest.MonkeyPatch()
    mp.setenv("SPHBENCH_CACHE_DIR", str(tmp_path_factory.mktemp("wu_cache")))
    clear_cache()
    yield
    clear_cache()
    mp.undo()


def solve(alpha, resolution=1.0, **kw):
    return WuJet(alpha, resolution, estimate_error=False, **kw).solve()


def wagner(alpha):
    """Wagner's leading order for alpha -> 90 deg: root height, peak Cp, C_F, jet speed."""
    t = math.tan(math.radians(alpha))
    return {"root": 0.5 * math.pi * t, "peak": math.pi**2 / 8 * t * t, "cf": math.pi**3 / 8 * t * t, "v": math.pi * t}


# --- parameters -----------------------------------------------------------------------------
def test_parameters_are_declared_with_defaults():
    assert set(WuJet.defaults) <= set(WuJet.parameters)
    assert "alpha_deg" in WuJet.parameters and "alpha_deg" not in WuJet.defaults
    job = WuJet(60)
    assert job.resolution == 1.0 and job.far_radius > 0 and job.cut_height > 0
    assert repr(job).startswith("WuJet(alpha_deg=60.0")


@pytest.mark.parametrize(
    "kwargs,match",
    [
        (dict(alpha_deg=0.0), r"alpha_deg must be in \[3, 85\]"),
        (dict(alpha_deg=90.0), r"alpha_deg must be in \[3, 85\]"),
        (dict(alpha_deg=86.0), r"alpha_deg must be in \[3, 85\]"),
        (dict(alpha_deg=float("nan")), r"alpha_deg must be in"),
        (dict(alpha_deg="steep"), r"alpha_deg must be a real number"),
        (dict(alpha_deg=True), r"alpha_deg must be a real number"),
        (dict(alpha_deg=45, resolution=0.25), r"resolution must be in \[0.5, 16\]"),
        (dict(alpha_deg=45, far_radius=3.0), r"far_radius must be in"),
        (dict(alpha_deg=45, cut_height=1.0), r"cut_height must be in"),
        (dict(alpha_deg=45, cut_height=3.6), r"cut_height must be in"),
        (dict(alpha_deg=45, estimate_error="yes"), r"estimate_error must be True or False"),
        (dict(alpha_deg=45, cache=1), r"cache must be True or False"),
    ],
)
def test_bad_parameters_name_the_parameter_and_range(kwargs, match):
    with pytest.raises(ValueError, match=match):
        WuJet(**kwargs)


# --- the boundary-element kernels -------------------------------------------------------------
def _contour(n_fs, R=20.0, beta=math.radians(45.0)):
    """Cut, curved 'free surface' and far arc of the solver's shape, with n_fs surface panels."""
    cut = -0.3 * np.sin(0.5 * np.pi * np.linspace(0, 1, n_fs // 12 + 1)) + 2j
    s = np.linspace(0, 1, n_fs + 1) ** 1.5
    f = 1 + R * np.exp(1j * (np.pi - beta))
    p0, p1, p2 = -0.3 + 2j, -0.3 + 0.3j, -1.2 + 0.5j
    fs = (1 - s) ** 3 * p0 + 3 * (1 - s) ** 2 * s * p1 + 3 * (1 - s) * s**2 * p2 + s**3 * f
    arc = 1 + R * np.exp(1j * np.linspace(np.pi - beta, np.pi, n_fs // 5 + 1))
    return np.concatenate([cut, fs[1:], arc[1:]]), cut.size - 1 + n_fs


def _even_harmonic(z):
    """Harmonic in the liquid, even in x and in y (so it meets the wall and symmetry conditions)."""
    src = -0.2 + 4j  # outside the four-fold domain, as are its images
    return 0.3 * (z**2).real + 1e-4 * (z**4).real + sum(np.log(np.abs(z - p)) for p in wu_bem.image_points(src))


def test_bem_recovers_an_even_harmonic_function_at_second_order():
    """Dirichlet data on cut and surface, the exact flux on the arc: interior values converge as h^2.

    Straight panels with linear potential and constant flux are second order away from the
    boundary; doubling the panels must divide the interior errors of the potential and of its
    gradient by about 4 (measured 3.96; accept >= 3.3); measured errors at 200 panels 4.3e-4 and
    4.0e-4, bounded here by 1e-3.
    """
    errs = []
    pts = np.array([-0.1 + 0.5j, -0.5 + 1.0j, 0.0 + 0.0j, 0.0 + 1.0j, -3.0 + 1.0j])
    for n in (100, 200):
        nodes, i_f = _contour(n)
        p1, p2 = nodes[:-1], nodes[1:]
        L, t, nrm, mid = wu_bem.panel_geometry(p1, p2)
        S, D0, D1 = wu_bem.influence(mid, p1, p2, np.arange(p1.size))
        h = 1e-6
        g = (_even_harmonic(mid + h) - _even_harmonic(mid - h) + 1j * (_even_harmonic(mid + 1j * h)
             - _even_harmonic(mid - 1j * h))) / (2 * h)
        flux = (g * np.conj(nrm)).real
        phi = _even_harmonic(nodes)
        # unknown flux on the cut and surface panels (collocated there), the exact flux on the arc
        d = np.arange(p1.size) < i_f
        rhs = ((D0 - D1) * phi[:-1] + D1 * phi[1:]).sum(axis=1) - np.pi * (phi[:-1] + phi[1:]) - S[:, ~d] @ flux[~d]
        sig = flux.copy()
        sig[d] = np.linalg.solve(S[d][:, d], rhs[d])
        val, grad = wu_bem.evaluate(pts, p1, p2, phi[:-1], phi[1:], sig)
        exact_grad = (_even_harmonic(pts + h) - _even_harmonic(pts - h) + 1j * (_even_harmonic(pts + 1j * h)
                      - _even_harmonic(pts - 1j * h))) / (2 * h)
        errs.append([np.abs(val - _even_harmonic(pts)).max(), np.abs(grad - exact_grad).max()])
    errs = np.array(errs)
    assert np.all(errs[1] < 1e-3)
    assert np.all(errs[0] / errs[1] > 3.3)


def test_influence_gradients_match_finite_differences():
    rng = np.random.default_rng(3)
    n = 6
    p = np.cumsum(rng.uniform(0.2, 1, n + 1) * np.exp(1j * rng.uniform(2.0, 2.6, n + 1))) - 0.3 + 2j
    p1, p2 = p[:-1], p[1:]
    zc = np.concatenate([0.5 * (p1 + p2), [-0.7 + 0.4j]])
    own = np.concatenate([np.arange(n), [-1]])
    grads = wu_bem.influence_gradients(zc, p1, p2, own)
    base = wu_bem.influence(zc, p1, p2, own)
    h = 1e-7
    worst = 0.0
    for j in range(n):
        for d in (1.0, 1j):
            q2 = p2.copy()
            q2[j] += h * d
            new = wu_bem.influence(zc, p1, q2, own)
            for k in range(3):
                fd = (new[k][:, j] - base[k][:, j]) / h
                an = (np.conj(grads[k][2][:, j]) * d).real
                mask = np.arange(zc.size) != j  # self entries carry total derivatives
                worst = max(worst, np.abs(fd - an)[mask].max() / max(1.0, np.abs(an).max()))
    # forward differences with h = 1e-7 are good to ~1e-6 here
    assert worst < 1e-5


def test_least_squares_jacobian_is_exact():
    """The analytic Jacobian equals central differences of the residual (45 deg, coarse).

    Central differences with h = 1e-6 carry truncation ~1e-12 and round-off ~1e-10/1e-6, so
    columns must agree to 1e-3 relative; a missing term (e.g. the data's dependence on s_F or
    on the far end) shows as a few per cent.
    """
    sol = solve(45, 0.5)
    beta = math.radians(45.0)
    ctl = wu_solver.Controls(beta=beta, R=sol.far_radius, eta_c=sol.cut_height, resolution=0.5)
    shape, _ = wu_solver._path_solution(45.0)
    shape = wu_solver.remap_shape(shape, ctl)
    prob = wu_solver.Problem(wu_solver.make_layout(shape, ctl), ctl)
    x = prob.pack(shape)
    jac = prob.jacobian(x)
    fd = np.empty_like(jac)
    for k in range(x.size):
        h = 1e-6 * max(1.0, abs(x[k]))
        xp, xm = x.copy(), x.copy()
        xp[k] += h
        xm[k] -= h
        fd[:, k] = (prob.residual(xp) - prob.residual(xm)) / (2 * h)
    rel = np.linalg.norm(jac - fd, axis=0) / np.linalg.norm(fd, axis=0)
    assert rel.max() < 1e-3


# --- convergence and the exact constraints at 45 deg -----------------------------------------------
def test_convergence_with_resolution_is_second_order_45():
    """Peak, its position, C_F, corner pressure, jet speed: successive differences fall by ~4.

    Measured ratios are 4.0 +- 0.1; accept >= 3 (second order) and require the resolution-2
    values to be within 1e-4 relative of the Richardson extrapolation (the digits we trust).
    """
    sols = [solve(45, r) for r in (0.5, 1.0, 2.0)]
    for get in (lambda s: s.peak.value, lambda s: s.peak.y_over_S, lambda s: s.force_coefficient,
                lambda s: s.corner_pressure, lambda s: s.jet.speed):
        q = [get(s) for s in sols]
        d1, d2 = q[1] - q[0], q[2] - q[1]
        assert abs(d1 / d2) > 3.0
        extrap = q[2] + d2 / 3.0
        assert abs(q[2] - extrap) < 1e-4 * abs(extrap)


def test_thesis_values_45_and_60_degrees():
    """Thesis (Wu): peak P/(rho u0^2) 'about 2' at 45 deg and 4.3 at 60 deg.

    Quoted to two significant figures, i.e. +-0.05; the peak lies off the corner (y/S ~ 1.3
    and 2.6), below the jet root.
    """
    s45, s60 = solve(45), solve(60)
    assert abs(s45.peak.value - 2.0) < 0.05
    assert abs(s60.peak.value - 4.3) < 0.05
    assert 1.2 < s45.peak.y_over_S < s45.jet.root_y_over_S
    assert 2.5 < s60.peak.y_over_S < s60.jet.root_y_over_S
    assert s45.peak.value > s45.corner_pressure > 0.5


def test_force_from_pressure_momentum_and_energy_agree_45():
    """C_F from the wall pressure, the momentum balance and the energy balance.

    Both balances converge at second order towards the pressure integral (measured residuals
    3e-5 / 7e-6 for momentum, 3e-4 / 7e-5 for energy at resolution 1 / 2); tolerances are
    twice the measured values, and the residual must fall with resolution.
    """
    s1, s2 = solve(45, 1.0), solve(45, 2.0)
    assert s2.identities["momentum_residual"] < 2e-5
    assert s2.identities["energy_residual"] < 1.5e-4
    assert s2.identities["energy_residual"] < 0.4 * s1.identities["energy_residual"]
    assert s2.identities["momentum_residual"] < 0.5 * s1.identities["momentum_residual"]


def test_kinematic_condition_and_arc_length_law_45():
    """The relative speed falls off linearly with arc length (imposed) with |w.n|/q -> 0, and the
    jet speed this law implies (arc-length budget from the far field) equals the BEM's mean
    velocity through the cut. Measured: |w.n|/q 4e-6, jet speeds 1.6e-7 apart at resolution 2.
    """
    s = solve(45, 2.0)
    assert s.identities["kinematic_residual"] < 2e-5
    assert s.identities["arc_length_law_residual"] < 1e-6
    assert abs(s.identities["jet_speed_from_cut_flux"] - s.jet.speed) < 1e-5
    # the jet beyond the cut is uniform: no pressure left on the wall at the cut
    assert abs(s.identities["cp_at_cut"]) < 1e-6


def test_far_field_truncation_and_mass_balance_45():
    """Halving and doubling R: the solution error falls like R^(-2 lambda) (lambda = 2 at
    45 deg: factor 16, measured 17) and the area (mass) balance like R^(-lambda) (factor 4,
    measured 4.03). Accept [8, 32] and [3.5, 4.5].
    """
    R = WuJet(45).far_radius
    sols = [solve(45, 1.0, far_radius=f * R) for f in (0.5, 1.0, 2.0)]
    peak = [s.peak.value for s in sols]
    ratio = (peak[1] - peak[0]) / (peak[2] - peak[1])
    assert 8.0 < ratio < 32.0
    area = [s.identities["area_balance"] for s in sols]
    assert 3.5 < area[0] / area[1] < 4.5 and 3.5 < area[1] / area[2] < 4.5


def test_jet_cut_height_does_not_matter_45():
    """Moving the cut from 30 % to 70 % of the way from root to tip changes nothing but the
    jet thickness at the cut (ballistic jet): peak and C_F by < 2e-6 relative."""
    v, root = wu_solver.estimates(math.radians(45))
    low = solve(45, 1.0, cut_height=root + 0.3 * (v - root))
    high = solve(45, 1.0, cut_height=root + 0.7 * (v - root))
    assert abs(low.peak.value - high.peak.value) < 2e-6 * low.peak.value
    assert abs(low.force_coefficient - high.force_coefficient) < 2e-6 * low.force_coefficient
    assert abs(low.jet.speed - high.jet.speed) < 1e-5
    assert low.jet.thickness_at_cut > 1.5 * high.jet.thickness_at_cut
    # both describe the same jet: the thickness of one at the other's cut agrees
    assert abs(low.jet_thickness(high.jet.cut_y_over_S) - high.jet.thickness_at_cut) < 1e-3


def test_error_estimate_bounds_the_actual_error_45():
    """The solver's own estimate at resolution 1 bounds its actual error, measured against the
    Richardson extrapolation of resolutions 1 and 2 taken at twice the radius, and is not wildly
    pessimistic (< 5x the actual error)."""
    est = WuJet(45, 1.0).solve()
    far = solve(45, 2.0, far_radius=2 * WuJet(45).far_radius)
    fine, coarse = solve(45, 2.0), solve(45, 1.0)
    for name, get in (("peak", lambda s: s.peak.value), ("force_coefficient", lambda s: s.force_coefficient),
                      ("corner_pressure", lambda s: s.corner_pressure), ("jet_speed", lambda s: s.jet.speed)):
        ref = get(far) + (get(fine) - get(coarse)) / 3.0  # Richardson in resolution, at twice R
        actual = abs(get(est) - ref)
        bound = est.error_estimate[name]["total"]
        assert actual <= bound, name
        assert bound < 5 * actual + 1e-6, name


# --- limits ---------------------------------------------------------------------------------
def _steady_impingement(y_over_S, alpha):
    """Wall pressure of a steady 2D jet of half-width b = tan(alpha) hitting a wall (free streamlines).

    Parametric form in the wall speed q: y = (4 b/pi)(artanh q + arctan q), Cp = (1 - q^2)/2.
    """
    b = math.tan(math.radians(alpha))
    q = np.linspace(0.0, 1.0 - 1e-9, 200001)
    y = 4 * b / math.pi * (np.arctanh(q) + np.arctan(q))
    return np.interp(y_over_S, y, 0.5 * (1 - q * q))


def test_small_angle_limit_is_steady_jet_impingement():
    """alpha -> 0: quasi-steady impingement of a sheet of half-thickness tan(alpha): Cp(0) -> 1/2,
    C_F -> tan(alpha) (momentum flux), jet speed -> 1, maximum at the corner. The deviations
    are first order in alpha: halving alpha from 10 to 5 deg halves them (measured ratios 1.94,
    2.27, 1.94; accept [1.6, 2.6]), and so does the distance to the steady wall-pressure profile.
    """
    devs = {}
    for a in (5.0, 10.0):
        s = solve(a, 1.0)
        t = math.tan(math.radians(a))
        y = np.linspace(0, 4 * t, 200)
        prof = np.abs(s.wall_pressure(y) - _steady_impingement(y, a)).max()
        assert s.peak.y_over_S == 0.0 and s.peak.value == s.corner_pressure
        devs[a] = np.array([s.corner_pressure - 0.5, s.force_coefficient / t - 1, s.jet.speed - 1, prof])
        assert np.all(devs[a] > 0)
    ratio = devs[10.0] / devs[5.0]
    assert np.all((ratio > 1.6) & (ratio < 2.6)), ratio
    assert devs[5.0][0] < 0.12  # Cp(0) within 0.12 of 1/2 at 5 deg


def test_peak_grows_towards_wagner_as_alpha_approaches_90():
    """Towards a flat impact the peak grows like tan^2(alpha) and approaches Wagner's
    (pi^2/8) tan^2(alpha) from above, the relative excess falling like (90 - alpha)^2 (measured
    0.173 at 60 deg, 0.063 at 70 deg: ratio 0.36, (20/30)^2 = 0.44); the peak position and the jet
    speed approach (pi/2) tan(alpha) and pi tan(alpha)."""
    out = {}
    for a in (60.0, 65.0, 70.0):
        s = solve(a, 0.5)  # coarse: the quantities compared are converged to ~1e-4
        w = wagner(a)
        out[a] = (s.peak.value, s.peak.value / w["peak"] - 1, s.peak.y_over_S / w["root"], s.jet.speed / w["v"])
    assert out[60][0] < out[65][0] < out[70][0]
    assert 0 < out[70][1] < out[65][1] < out[60][1]
    assert 0.25 < out[70][1] / out[60][1] < 0.6
    assert abs(out[70][2] - 1) < abs(out[60][2] - 1) < 0.1
    assert 1 < out[70][3] < out[60][3] < 1.1


# --- API and cache --------------------------------------------------------------------------
def test_solution_api():
    s = solve(45, 1.0)
    assert isinstance(s, WuJetSolution) and isinstance(s.peak, Peak) and isinstance(s.jet, Jet)
    assert s["peak"] is s.peak and set(s.as_dict()) == set(WuJetSolution.fields)
    with pytest.raises(KeyError, match="unknown field"):
        s["nope"]
    # wall pressure: symmetric, scalar in -> scalar out, the table is the same function, zero in the jet
    y = np.array([0.0, 0.3, s.peak.y_over_S, 1.6])
    assert np.allclose(s.wall_pressure(y), s.wall_pressure(-y), rtol=0, atol=0)
    assert np.ndim(s.wall_pressure(0.7)) == 0
    assert abs(s.wall_pressure(s.peak.y_over_S) - s.peak.value) < 1e-12
    k = s.wall_y.size // 3
    assert abs(s.wall_pressure(s.wall_y[k]) - s.wall_cp[k]) < 1e-12
    assert np.all(s.wall_pressure([s.cut_height + 0.1, s.jet.tip_y_over_S + 1]) == 0.0)
    assert np.all(s.wall_pressure(np.linspace(0, s.peak.y_over_S, 50)) <= s.peak.value + 1e-12)
    # force coefficient is the integral of the wall pressure
    yy = np.linspace(0, s.cut_height, 20001)
    assert abs(np.trapezoid(s.wall_pressure(yy), yy) - s.force_coefficient) < 1e-4
    # free surface: from the jet tip on the wall, through the cut corner, out to the free-flight line
    x, yv = s.free_surface()
    assert x[0] == 0.0 and yv[0] == pytest.approx(s.jet.tip_y_over_S)
    assert np.any(np.isclose(yv, s.cut_height)) and np.all(x <= 0)
    far = slice(-5, None)
    line = (1 - x[far]) * math.tan(math.radians(45))
    assert np.all(np.abs(yv[far] - line) < 1e-3 * np.abs(x[far]))
    xr, _ = s.free_surface(include_jet=False, r_max=5.0)
    assert np.all(np.hypot(xr, _) <= 5.0) and xr[0] == pytest.approx(-s.jet.thickness_at_cut)
    # jet: tapers linearly to the tip, thicker towards the root
    h = s.jet_thickness([s.jet.root_y_over_S + 0.05, s.cut_height, 0.5 * (s.cut_height + s.jet.tip_y_over_S)])
    assert h[0] > h[1] > h[2] > 0 and h[1] == pytest.approx(s.jet.thickness_at_cut)
    assert np.isnan(s.jet_thickness(0.5))
    # field: free flight deep in the wedge, Cp matches the wall values, NaN outside the liquid
    # (the disturbance of the free flight: velocity ~ r^-(lambda+1) = r^-3, pressure ~ r^-lambda = r^-2)
    # (points inside the truncation circle |z - 1| < R = 29)
    phi, u, v, cp = s.field([-12.0, -1e-9, -1.0, 0.5, -24.0], [1.2, 0.4, 5.0, 0.4, 2.4])
    assert abs(u[0] - 1) < 1e-2 and abs(v[0]) < 1e-2 and abs(cp[0]) < 0.1
    assert abs(u[4] - 1) < abs(u[0] - 1) / 4 and abs(cp[4]) < abs(cp[0]) / 2.5
    assert abs(cp[1] - s.wall_pressure(0.4)) < 1e-6 and abs(u[1]) < 1e-6
    assert np.isnan(phi[2])  # above the free surface
    phi_m, u_m, v_m, cp_m = s.field(-0.5, 0.4)  # (0.5, 0.4) is its mirror image across the wall
    assert abs(u[3] + u_m) < 1e-12 and abs(v[3] - v_m) < 1e-12 and abs(cp[3] - cp_m) < 1e-12


def test_disk_cache_roundtrip_is_exact_and_atomic(monkeypatch):
    job = WuJet(50, 0.5, estimate_error=False)
    first = job.solve()
    path = job.cache_path
    assert path.is_file() and path.parent == cache_dir()
    assert not list(path.parent.glob("*.tmp"))
    clear_cache()  # memory only: the next solve must come from the file, never from the solver
    from references.wu import solver as wu_solver

    def no_solve(*args, **kwargs):
        raise AssertionError("the solver ran although the solution was cached on disk")

    monkeypatch.setattr(wu_solver, "run", no_solve)
    again = WuJet(50, 0.5, estimate_error=False).solve()
    assert again is not first
    for name in ("wall_y", "wall_cp", "boundary_x", "boundary_phi", "boundary_flux"):
        assert np.array_equal(getattr(again, name), getattr(first, name))
        assert not getattr(again, name).flags.writeable
    assert again.peak == first.peak and again.jet == first.jet and again.identities == first.identities
    assert json.loads(json.dumps(again.identities)) == again.identities
    # every parameter is part of the key
    assert WuJet(50, 0.5, cut_height=job.cut_height * 1.01).cache_path != path
    assert WuJet(50, 1.0).cache_path != path


# --- near a flat impact (slow) -----------------------------------------------------------------
@slow
@pytest.mark.slow
def test_80_degrees_converges_and_compares_with_wu_and_wagner():
    """80 deg: second-order convergence (resolution 1, 2, 4), identities, and the published values.

    Thesis (reading Wu's figure): peak 43 at y/S 9.5. This solver: 40.26 at 8.94, converged to
    1e-4 relative; the quoted figure values are 6-7 % higher (an angle offset of 0.35 deg would
    explain both). Accept 8 % on both so that the comparison stays meaningful. Wagner's leading
    order (39.7 at 8.9) must be approached from above within 3 %.
    """
    sols = [solve(80, r) for r in (1.0, 2.0, 4.0)]
    q = [s.peak.value for s in sols]
    assert abs((q[1] - q[0]) / (q[2] - q[1])) > 3.0
    s = sols[-1]
    assert abs(s.peak.value - 43.0) < 0.08 * 43.0 and abs(s.peak.y_over_S - 9.5) < 0.08 * 9.5
    w = wagner(80)
    assert 1.0 < s.peak.value / w["peak"] < 1.03 and abs(s.peak.y_over_S / w["root"] - 1) < 0.03
    assert s.identities["energy_residual"] < 2e-4 and s.identities["momentum_residual"] < 5e-4
    assert s.identities["kinematic_residual"] < 1e-3
    est = WuJet(80, 2.0).solve().error_estimate
    assert abs(sols[1].peak.value - s.peak.value) < est["peak"]["total"]


@slow
@pytest.mark.slow
def test_85_degrees_is_within_reach():
    s = solve(85, 1.0)
    w = wagner(85)
    assert 1.0 < s.peak.value / w["peak"] < 1.01
    assert s.identities["energy_residual"] < 1e-3
    assert ALPHA_RANGE[1] == 85.0
