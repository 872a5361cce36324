"""The gather form of the right-hand side's pair loop, on the CPU: the oracle of the symmetric kernel.

``sphbench.core.physics.pair_rhs`` evaluates every pair once and adds it to both particles (Newton's third
law); ``sphbench.core.gather.particle_rates`` is the same physics written as a plain gather, one particle at
a time over all its neighbours, as the solver had it before the symmetric loop and as the CUDA backend runs
it. This loops it over the particles on the CPU, for tests/test_pair_rhs.py: the two differ only in the
order of the sums, so they agree to round-off. The same for delta-SPH's density gradient.
"""

import numba as nb
import numpy as np

from sphbench.core.gather import particle_rates
from sphbench.core.physics import density_gradient_at


@nb.njit(cache=True, parallel=True)
def gather_pair_rhs(particles, cells, support, terms):
    """drho, du, dv and the three powers of every fluid particle (``particle_rates``'s arguments)."""
    out = np.empty((6, particles.n_fluid))
    for i in nb.prange(particles.n_fluid):
        (out[0, i], out[1, i], out[2, i], out[3, i], out[4, i], out[5, i]) = particle_rates(
            i, particles.rank[i], particles, cells, support, terms)
    return out


@nb.njit(cache=True, parallel=True)
def gather_density_gradient(particles, cells, support, selection):
    """The renormalised density gradient of every fluid particle, gathered particle by particle over all its
    neighbours (``density_gradient_at``, as the CUDA kernels run it): the oracle of the solver's symmetric
    ``physics.renormalised_density_gradient``."""
    gx = np.empty(particles.n_fluid)
    gy = np.empty(particles.n_fluid)
    for i in nb.prange(particles.n_fluid):
        gx[i], gy[i] = density_gradient_at(i, particles.rank[i], particles, cells, support, selection)
    return gx, gy


def gather_derivatives(solver, t, state):
    """``Solver.derivatives`` with the gather kernel: d(state)/dt and the powers (walls, viscosity, diffusion)."""
    nbh = solver.neighbourhood(t, state)
    terms = solver.pair_terms(nbh.c, solver.density_gradients(nbh), nbh.visibility, nbh.phase)
    drho, du, dv, p_wall, p_visc, p_diff = gather_pair_rhs(nbh.particles, nbh.cells, solver.support, terms)
    rates = np.stack((state[2], state[3], du, dv, drho))
    powers = None if terms.budget is None else np.array([p_wall.sum(), p_visc.sum(), p_diff.sum()])
    return rates, powers
