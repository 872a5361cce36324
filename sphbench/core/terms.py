"""The pair terms of the SPH right-hand side, each one inlined function of a pair's fields, written once.

Convention (proved by tests/test_physics.py): x_ij = x_i - x_j, grad_i W_ij = F(r) x_ij with F = W'(r)/r < 0,
so
    drho_i/dt = rho_i sum_j (u_i - u_j) . grad_i W_ij V_j + D_i                               (eq. 2.22)
    du_i/dt   = -1/rho_i sum_j (P_i + P_j) grad_i W_ij V_j
                + alpha eps c0 rho0 / rho_i sum_j pi_ij grad_i W_ij V_j + g                   (eqs. 2.15, 2.27)
with pi_ij = u_ij . x_ij / (|x_ij|^2 + 0.01 eps^2), and D_i = sum_j psi_ij n_ij . grad_i W_ij V_j where
n_ij = (x_j - x_i)/r, so n_ij . grad_i W_ij = -r F > 0 (eq. 2.23):
    Rusanov:   psi_ij = max(c_i, c_j) (rho_j - rho_i - Delta rho_ij), Delta rho_ij the hydrostatic density
               difference between the two positions, from the EOS (zero without gravity)       (eq. 2.24)
    delta-SPH: psi_ij = delta c0 eps (2 (rho_j - rho_i)/r - (<grad rho>_i + <grad rho>_j) . n_ij)  (eq. 2.25)
Several phases (``sphbench.core.phases``): each particle's EOS is its phase's row of a table; the diffusion acts only
between particles of one phase; the cohesion term a / rho_i sum_{j same phase} (rho_i^2 + rho_j^2) grad W V_j
acts on a cohesive phase; Chen et al.'s variant replaces P_i + P_j by P_j; the weighted interface replaces it,
in a pair of two phases only, by 2 p~_ij = 2 (rho_j P_i + rho_i P_j) / (rho_i + rho_j) (the density-weighted
inter-particle pressure of Adami, Hu & Adams 2013, eq. 7, not in the thesis; docs/results/hydrostatic2_interface.md).

A term takes the two particles of a pair (``Side``: ``own`` is a, ``other`` is b) and their ``Pair`` geometry,
and returns its value for both: (for a, for b), each written as that particle's own sum over its neighbours
(same operands, same order of operations). The symmetric tile sweep (``physics.pair_rhs``) adds both; a gather
over one particle's neighbours (``gather.particle_rates``: the CUDA kernels and the tests' oracle) keeps the
first, and the compiler drops the second. ``pair_rates`` sums a scene's terms; it is chosen by the type of
the scene's ``records.Terms`` (``specialise.by_types``), so an unused term is not compiled.

A new term is one function here, its line in ``pair_rates`` and its scheme field: the CPU sweep, the gather and
the CUDA kernels all call ``pair_rates`` (docs/adding_a_term.md).
"""

from __future__ import annotations

from collections import namedtuple

import numba as nb

from sphbench.core.eos import hydrostatic_jump, jump_series
from sphbench.core.specialise import by_types, given

Side = namedtuple("Side", "x y u v rho p vol phase cohesion delta k2 k3 c inv_c2 grad_x grad_y")
Side.__doc__ = ("One particle of a pair: its fields, its phase, and what its phase and the scene give it (the "
                "cohesion and delta-SPH coefficients, the hydrostatic series (``eos.jump_series``), the sound speed "
                "and 1/c^2, the renormalised density gradient); zero where the scene does not use them.")

Pair = namedtuple("Pair", "dx dy r2 r f gwx gwy")
Pair.__doc__ = "x_ab = x_a - x_b, r^2, r, F(r) and grad_a W_ab = F x_ab (grad_b W_ba = -grad_a W_ab)."

PairRates = namedtuple("PairRates", "rho_a rho_b coef_a coef_b diff_a diff_b pij_a pij_b")
PairRates.__doc__ = ("A pair's terms for both particles: d rho/dt (continuity and diffusion), the force's coefficient "
                     "of its own kernel gradient (times rho: du_a/dt = coef_a grad_a W / rho_a), the diffusion "
                     "alone and the viscous pi V (the energy budget's shares).")


@by_types
def _phase_fields(terms, s):
    """(phase, cohesion coefficient a) of slot s; (0, 0) in a scene of one phase."""
    if given(terms, "phase"):
        return lambda terms, s: (terms.phase[s], terms.cohesion[terms.phase[s]])
    return lambda terms, s: (0, 0.0)


@by_types
def _delta_fields(terms, s, k):
    """(delta c0 eps, the renormalised density gradient) of slot s, of phase k; zero without delta-SPH."""
    if not given(terms, "delta"):
        return lambda terms, s, k: (0.0, 0.0, 0.0)
    if given(terms, "phase"):
        return lambda terms, s, k: (terms.phase_delta[k], terms.grad_x[s], terms.grad_y[s])
    return lambda terms, s, k: (terms.delta, terms.grad_x[s], terms.grad_y[s])


@by_types
def _speed_fields(terms, s):
    """(c, 1/c^2) of slot s for the Rusanov flux (1/c^2 only with gravity, for its hydrostatic jump)."""
    if not given(terms, "sound_speed"):
        return lambda terms, s: (0.0, 0.0)
    if given(terms, "gx"):
        return lambda terms, s: (terms.sound_speed[s], 1.0 / (terms.sound_speed[s] * terms.sound_speed[s]))
    return lambda terms, s: (terms.sound_speed[s], 0.0)


@nb.njit(cache=True, inline="always")
def side_of(terms, particles, s):
    """Sorted slot ``s`` as a ``Side`` of the scene's ``terms``."""
    k, cohesion = _phase_fields(terms, s)
    delta, grad_x, grad_y = _delta_fields(terms, s, k)
    c, inv_c2 = _speed_fields(terms, s)
    k2, k3 = jump_series(terms.table[k, 2], terms.table[k, 3] != 0.0)
    return Side(particles.x[s], particles.y[s], particles.u[s], particles.v[s], particles.rho[s], particles.p[s],
                particles.vol[s], k, cohesion, delta, k2, k3, c, inv_c2, grad_x, grad_y)


@nb.njit(cache=True, inline="always")
def continuity(own, other, pair):
    """rho_a (u_a - u_b) . grad_a W_ab V_b; for b the same dot product ((u_b - u_a) . grad_b W_ba)."""
    dot = (own.u - other.u) * pair.gwx + (own.v - other.v) * pair.gwy
    return own.rho * (dot * other.vol), other.rho * (dot * own.vol)


@nb.njit(cache=True, inline="always")
def pressure_gradient(own, other):
    """-(P_a + P_b) V_b (the sigma = 1 form, eq. 2.15): the coefficient of each side's own kernel gradient."""
    return -((own.p + other.p) * other.vol), -((own.p + other.p) * own.vol)


@nb.njit(cache=True, inline="always")
def plain_pressure_gradient(own, other):
    """-P_b V_b: Chen et al.'s plain gradient (thesis eq. 5.10), which does not conserve momentum."""
    return -(other.p * other.vol), -(own.p * own.vol)


@nb.njit(cache=True, inline="always")
def weighted_pair_pressure(rho_a, p_a, rho_b, p_b):
    """2 p~_ab, p~_ab = (rho_b P_a + rho_a P_b) / (rho_a + rho_b): twice the density-weighted inter-particle
    pressure (Adami, Hu & Adams, J. Comput. Phys. 241, 2013, eq. 7), in place of P_a + P_b."""
    return 2.0 * (rho_b * p_a + rho_a * p_b) / (rho_a + rho_b)


@nb.njit(cache=True, inline="always")
def weighted_pressure_gradient(own, other):
    """-2 p~_ab V_b for a pair of two phases (``weighted_pair_pressure``). Symmetric in a and b, so the pair's
    forces are opposite (momentum conserved); at a water-air pair it is the air's pressure plus rho_air / rho_w
    of the difference, so the water's pressure increment over a kernel does not reach the air."""
    p_ab = weighted_pair_pressure(own.rho, own.p, other.rho, other.p)
    return -(p_ab * other.vol), -(p_ab * own.vol)


@nb.njit(cache=True, inline="always")
def cohesion(own, other):
    """a (rho_a^2 + rho_b^2) V_b between particles of one cohesive phase (Nugent & Posch, thesis eq. 5.8)."""
    coh = own.rho * own.rho + other.rho * other.rho
    return own.cohesion * (coh * other.vol), own.cohesion * (coh * own.vol)


@nb.njit(cache=True, inline="always")
def artificial_viscosity(own, other, pair, eps):
    """pi_ab V_b, pi_ab = u_ab . x_ab / (r^2 + 0.01 eps^2) (eq. 2.27), before its coefficient."""
    pi_ab = ((own.u - other.u) * pair.dx + (own.v - other.v) * pair.dy) / (pair.r2 + 0.01 * eps * eps)
    return pi_ab * other.vol, pi_ab * own.vol


@nb.njit(cache=True, inline="always")
def hydrostatic_jumps(own, other, gx, gy):
    """Delta rho of each side: the hydrostatic density difference to its neighbour's position (eq. 2.24)."""
    dphi = gx * (other.x - own.x) + gy * (other.y - own.y)
    series = (own.k2, own.k3)   # one phase: the diffusion pairs no two phases
    return (hydrostatic_jump(own.rho, dphi, own.inv_c2, series),
            hydrostatic_jump(other.rho, -dphi, other.inv_c2, series))


@nb.njit(cache=True, inline="always")
def rusanov_flux(own, other, pair, jump_a, jump_b):
    """max(c_a, c_b) jump r F V_b: the Rusanov flux's share of each side, its density jump given (eq. 2.24)."""
    c_ab = max(own.c, other.c)
    return c_ab * jump_a * pair.r * pair.f * other.vol, c_ab * jump_b * pair.r * pair.f * own.vol


@nb.njit(cache=True, inline="always")
def delta_sph_flux(own, other, pair):
    """psi r F V_b of delta-SPH (eq. 2.25), the 1/r of psi cancelled by the r of n . grad W."""
    gsum = (own.grad_x + other.grad_x) * pair.dx + (own.grad_y + other.grad_y) * pair.dy
    return (own.delta * (2.0 * (other.rho - own.rho) + gsum) * pair.f * other.vol,
            own.delta * (2.0 * (own.rho - other.rho) - gsum) * pair.f * own.vol)


@nb.njit(cache=True, inline="always")
def viscous_power(own, u_dot_gw, pij, visc_scale):
    """The viscous power of a pair on ``own`` (``u_dot_gw``: its velocity . its own kernel gradient; ``pij``: its
    pi V)."""
    return own.vol * visc_scale * pij * u_dot_gw


@nb.njit(cache=True, inline="always")
def wall_power(own, other, gwx, gwy, u_dot_gw, visc_power):
    """The power of a ghost ``other`` on ``own``, the wall's work: its viscous power and its pressure's."""
    return visc_power - own.vol * other.vol * (other.p * u_dot_gw + own.p * (other.u * gwx + other.v * gwy))


@by_types
def viscosity_scale(terms):
    """The coefficient of the viscous sum: alpha eps c0 rho0 in one phase, 1 for several phases (their pair
    coefficients multiply each pair's pi V, ``pair_rates``), as ``records.SceneTerms`` sets it; 1 without viscosity."""
    if given(terms, "viscosity"):
        return lambda terms: terms.viscosity
    return lambda terms: 1.0


@by_types
def pair_rates(terms, support, own, other, pair):
    """The scene's terms of one pair, for both particles (``PairRates``)."""
    MULTI = given(terms, "phase")
    PLAIN = given(terms, "plain_gradient")
    WEIGHTED = given(terms, "weighted_interface")
    VISCOSITY = given(terms, "viscosity")
    RUSANOV = given(terms, "sound_speed")
    GRAVITY = given(terms, "gx")
    DELTA = given(terms, "delta")

    def rates(terms, support, own, other, pair):
        if PLAIN:
            coef_a, coef_b = plain_pressure_gradient(own, other)
        elif MULTI and WEIGHTED and other.phase != own.phase:
            coef_a, coef_b = weighted_pressure_gradient(own, other)
        else:
            coef_a, coef_b = pressure_gradient(own, other)
        if MULTI and own.cohesion > 0.0 and other.phase == own.phase:
            coh_a, coh_b = cohesion(own, other)
            coef_a += coh_a
            coef_b += coh_b
        pij_a = 0.0
        pij_b = 0.0
        if VISCOSITY:
            pij_a, pij_b = artificial_viscosity(own, other, pair, support.eps)
            if MULTI:
                pij_a *= terms.pair_viscosity[own.phase, other.phase]
                pij_b *= terms.pair_viscosity[other.phase, own.phase]
            visc_scale = viscosity_scale(terms)
            coef_a += visc_scale * pij_a
            coef_b += visc_scale * pij_b
        diff_a = 0.0
        diff_b = 0.0
        if not MULTI or other.phase == own.phase:  # none across an interface: its density jump is physical
            if RUSANOV:
                jump_a = other.rho - own.rho
                jump_b = own.rho - other.rho
                if GRAVITY:
                    hydro_a, hydro_b = hydrostatic_jumps(own, other, terms.gx, terms.gy)
                    jump_a -= hydro_a
                    jump_b -= hydro_b
                flux_a, flux_b = rusanov_flux(own, other, pair, jump_a, jump_b)
                diff_a -= flux_a
                diff_b -= flux_b
            if DELTA:
                flux_a, flux_b = delta_sph_flux(own, other, pair)
                diff_a -= flux_a
                diff_b -= flux_b
        cont_a, cont_b = continuity(own, other, pair)
        return PairRates(cont_a + diff_a, cont_b + diff_b, coef_a, coef_b, diff_a, diff_b, pij_a, pij_b)
    return rates
