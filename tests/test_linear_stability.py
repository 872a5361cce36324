"""The linear (von Neumann) stability reference, tested on its own: RK4's known limits, the continuous kernel's
transform, the diffusions' small-k orders, and its prediction beside the solver's bisected limit."""

import math

import numpy as np
import pytest

from references.linear_stability import mode_rates, rk4_cfl_limit, rk4_limit


def test_rk4_limits_on_the_axes_are_the_classical_ones():
    assert rk4_cfl_limit([1j, -1j]) == pytest.approx(2.0 * math.sqrt(2.0), abs=1e-4)   # imaginary axis
    assert rk4_cfl_limit([-1.0]) == pytest.approx(2.785293563, abs=1e-4)              # real axis
    assert rk4_cfl_limit([0.0]) == math.inf


def test_the_acoustic_mode_is_the_continuous_gaussian_transform():
    # W^(k) = exp(-k^2 eps^2 / 4): |lambda| = c0 k W^(k) peaks at sqrt(2) exp(-1/2) c0 / eps = 0.858 c0 / eps;
    # the lattice sums differ by the truncation at 3 eps and the lattice's aliasing, each about 1e-3
    continuous = math.sqrt(2.0) * math.exp(-0.5)
    plain = rk4_limit("gaussian", 1.33, "none")
    assert plain.max_frequency == pytest.approx(continuous, rel=5e-3)
    assert plain.cfl_limit == pytest.approx(2.0 * math.sqrt(2.0) / plain.max_frequency, abs=1e-3)
    assert plain.max_damping == 0.0
    k = np.array([0.05])   # long waves: |G| -> k (the SPH gradient is consistent)
    g, _ = mode_rates(k, 0.0 * k, "gaussian", 1.33, "none")
    assert g[0] / (k[0] * 1.33) == pytest.approx(math.exp(-(k[0] * 1.33) ** 2 / 4.0), rel=1e-3)


def test_rusanov_damps_long_waves_at_order_two_and_delta_sph_at_order_four():
    k = np.array([0.02, 0.04])
    _, rusanov = mode_rates(k, 0.0 * k, "gaussian", 1.33, "rusanov")
    _, delta = mode_rates(k, 0.0 * k, "gaussian", 1.33, "delta")
    assert rusanov[1] / rusanov[0] == pytest.approx(4.0, rel=1e-3)
    # the renormalised gradients cancel delta-SPH's diffusion to second order (Antuono et al.): k^4
    assert delta[1] / delta[0] == pytest.approx(16.0, rel=1e-2)
    # Rusanov's coefficient: a = c0 (k^2 / 4) int r^2 |W'(r)| d^2r = (3 sqrt(pi) / 8) c0 eps k^2 for the Gaussian
    eps = 1.33
    assert rusanov[0] == pytest.approx(3.0 * math.sqrt(math.pi) / 8.0 * (k[0] * eps) ** 2, rel=5e-3)


def test_the_prediction_brackets_the_limits_the_solver_found():
    # docs/results/index.md, stability map (bisected with the solver, Gaussian kernel, kappa 1.33): every Rusanov
    # configuration near rest at its start is stable at 1.41 and unstable at 1.45; delta-SPH is stable at 2.9
    assert 1.41 <= rk4_limit("gaussian", 1.33, "rusanov").cfl_limit < 1.45
    assert rk4_limit("gaussian", 1.33, "delta").cfl_limit > 2.9


def test_bad_arguments_are_named():
    with pytest.raises(ValueError, match="diffusion"):
        rk4_limit("gaussian", 1.33, "upwind")
    with pytest.raises(ValueError, match="kappa"):
        rk4_limit("gaussian", 5.0, "none")
    with pytest.raises(ValueError, match="kernel"):
        rk4_limit("cubic", 1.33, "none")
