"""The SPH right-hand side (sphbench.core.physics through sphbench.core.solver.Solver): conservation, signs, diffusion
terms, feature set, and energy conservation of a short free oscillation."""

import math

import numpy as np
import pytest

from references.hydrostatic import HydrostaticColumn
from sphbench.core.eos import EquationOfState
from sphbench.core.features import Features
from sphbench.core.physics import renormalised_density_gradient
from sphbench.run.runner import simulate
from sphbench.core.scene import Particles, Scene
from sphbench.core.scheme import Scheme
from sphbench.core.solver import Solver
from sphbench.core.walls import ConstantVelocity, Wall, box_walls

EOS = EquationOfState(rho0=1000.0, c0=30.0, gamma=7.0)
DX = 0.05
KERNELS = ("gaussian", "wendland")


def make_scene(x, y, u, v, rho, mass, *, walls=(), gravity=(0.0, 0.0), kernel="gaussian", diffusion="none",
               viscosity=0.0, delta=0.1, eos=EOS, dx=DX, t_end=1.0, cfl=1.0, output_interval=None):
    return Scene(name="test", particles=Particles(x, y, u, v, rho, mass), eos=eos, dx=dx, t_end=t_end,
                 domain=(-5.0, 5.0, -5.0, 5.0), walls=list(walls), gravity=gravity,
                 scheme=Scheme(kernel=kernel, diffusion=diffusion, viscosity=viscosity, delta=delta, cfl=cfl),
                 output_interval=output_interval)


def rhs(scene, t=0.0):
    p = scene.particles
    state = np.stack((p.x, p.y, p.u, p.v, p.rho))
    d, _ = Solver(scene).derivatives(t, state)
    return d


def lattice(n=16, dx=DX, jitter=0.0, seed=0):
    rng = np.random.default_rng(seed)
    g = (np.arange(n) - 0.5 * (n - 1)) * dx
    X, Y = np.meshgrid(g, g)
    x = X.ravel() + rng.uniform(-jitter, jitter, n * n) * dx
    y = Y.ravel() + rng.uniform(-jitter, jitter, n * n) * dx
    return x, y


def random_blob(seed, n=16):
    """A randomly perturbed lattice blob with random densities (+-2 %), masses and velocities."""
    rng = np.random.default_rng(seed)
    x, y = lattice(n, jitter=0.15, seed=seed)
    rho = EOS.rho0 * (1.0 + 0.02 * rng.uniform(-1.0, 1.0, x.size))
    mass = EOS.rho0 * DX * DX * rng.uniform(0.95, 1.05, x.size)
    u = rng.normal(0.0, 0.5, x.size)
    v = rng.normal(0.0, 0.5, x.size)
    return x, y, u, v, rho, mass


def interior(x, y, margin):
    """Particles farther than ``margin`` from the edge of the square blob."""
    return (np.abs(x) < np.abs(x).max() - margin) & (np.abs(y) < np.abs(y).max() - margin)


# ------------------------------------------------------------------------------------------ conservation
@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("viscosity", (0.0, 0.2))
@pytest.mark.parametrize("seed", (1, 2))
def test_pair_forces_conserve_momentum(kernel, viscosity, seed):
    """sum_i m_i du_i/dt = 0: the pair terms V_i V_j (P_i + P_j) grad W_ij and V_i V_j pi_ij grad W_ij are
    antisymmetric. Round-off only: relative 1e-12 of sum |m a| (observed ~1e-17)."""
    x, y, u, v, rho, mass = random_blob(seed)
    d = rhs(make_scene(x, y, u, v, rho, mass, kernel=kernel, viscosity=viscosity, diffusion="rusanov"))
    fx, fy = mass * d[2], mass * d[3]
    scale = np.abs(fx).sum() + np.abs(fy).sum()
    assert scale > 0
    assert abs(fx.sum()) < 1e-12 * scale
    assert abs(fy.sum()) < 1e-12 * scale
    # the pair forces are central, so angular momentum is conserved too
    torque = x * fy - y * fx
    assert abs(torque.sum()) < 1e-12 * np.abs(torque).sum()
    # the derivative rows of the positions are the velocities
    np.testing.assert_array_equal(d[0], u)
    np.testing.assert_array_equal(d[1], v)


@pytest.mark.parametrize("kernel", KERNELS)
def test_energy_rate_vanishes_without_viscosity_and_diffusion(kernel):
    """dE/dt = sum m u . du + sum m P/rho^2 drho = 0 exactly for the semi-discrete system (the continuity and
    momentum forms are compatible); with viscosity it is negative."""
    x, y, u, v, rho, mass = random_blob(3)
    p = EOS.pressure(rho)

    def energy_rate(visc):
        d = rhs(make_scene(x, y, u, v, rho, mass, kernel=kernel, viscosity=visc, diffusion="none"))
        terms = np.concatenate((mass * (u * d[2] + v * d[3]), mass * p / rho**2 * d[4]))
        return terms.sum(), np.abs(terms).sum()

    rate, scale = energy_rate(0.0)
    assert abs(rate) < 1e-12 * scale
    rate_v, scale_v = energy_rate(0.2)
    assert rate_v < -1e-3 * scale_v


def test_derivatives_do_not_depend_on_particle_order():
    x, y, u, v, rho, mass = random_blob(4)
    scene = make_scene(x, y, u, v, rho, mass, viscosity=0.1, diffusion="delta", gravity=(0.0, -9.81),
                       walls=box_walls(-0.5, 0.5, -0.45, 1.0))
    d = rhs(scene)
    perm = np.random.default_rng(0).permutation(x.size)
    d_perm = rhs(make_scene(x[perm], y[perm], u[perm], v[perm], rho[perm], mass[perm], viscosity=0.1,
                            diffusion="delta", gravity=(0.0, -9.81), walls=box_walls(-0.5, 0.5, -0.45, 1.0)))
    scale = np.abs(d).max(axis=1, keepdims=True)
    np.testing.assert_allclose(d_perm, d[:, perm], rtol=0, atol=1e-12 * scale.max())


# ------------------------------------------------------------------------------------------ signs
@pytest.mark.parametrize("kernel", KERNELS)
def test_uniform_compression_raises_density(kernel):
    """u = -k x: div u = -2k, so drho/dt = -rho div u = 2 k rho0 in the interior.

    The lattice sum sum_j x_ij (x) grad W_ij V_j = -I holds to ~1e-3 for the Gaussian (its F jumps by
    2 exp(-9) / (pi eps^4) at the truncation radius; observed 9.8e-4) and ~2 % for Wendland (observed 2.1 %,
    its lattice error at eps/dx = 1.33), hence rtol 3e-3 and 4e-2.
    """
    k = 0.4
    x, y = lattice(20)
    rho = np.full(x.size, EOS.rho0)
    d = rhs(make_scene(x, y, -k * x, -k * y, rho, rho * DX * DX, kernel=kernel))
    support = 3.0 * 1.33 * DX if kernel == "gaussian" else 2.0 * 1.33 * DX
    inner = interior(x, y, support)
    assert inner.sum() > 20
    np.testing.assert_allclose(d[4][inner], 2 * k * EOS.rho0, rtol=3e-3 if kernel == "gaussian" else 4e-2)
    assert np.all(d[4] > 0)
    # expansion lowers it
    d_exp = rhs(make_scene(x, y, k * x, k * y, rho, rho * DX * DX, kernel=kernel))
    assert np.all(d_exp[4] < 0)


def _pair(u1, u2, rho, viscosity=0.0, kernel="gaussian"):
    x = np.array([0.0, DX])
    y = np.zeros(2)
    r = np.full(2, rho)
    return rhs(make_scene(x, y, np.array([u1, u2]), np.zeros(2), r, np.full(2, EOS.rho0 * DX * DX),
                          kernel=kernel, viscosity=viscosity))


@pytest.mark.parametrize("kernel", KERNELS)
def test_two_particles_signs(kernel):
    # approaching: both compress
    d = _pair(0.5, -0.5, EOS.rho0, kernel=kernel)
    assert d[4][0] > 0 and d[4][1] > 0
    # compressed (P > 0) at rest: they repel (particle 0 sits at the left)
    d = _pair(0.0, 0.0, 1.01 * EOS.rho0, kernel=kernel)
    assert d[2][0] < 0 < d[2][1]
    assert d[2][0] == pytest.approx(-d[2][1], rel=1e-14)
    np.testing.assert_array_equal(d[3], 0.0)
    # in tension (P < 0) they attract
    d = _pair(0.0, 0.0, 0.99 * EOS.rho0, kernel=kernel)
    assert d[2][0] > 0 > d[2][1]
    # approaching at P = 0 with viscosity: decelerated (pushed apart); receding: pulled together
    d = _pair(0.5, -0.5, EOS.rho0, viscosity=0.5, kernel=kernel)
    assert d[2][0] < 0 < d[2][1]
    d = _pair(-0.5, 0.5, EOS.rho0, viscosity=0.5, kernel=kernel)
    assert d[2][0] > 0 > d[2][1]
    # ... and without viscosity nothing acts at P = 0
    d = _pair(0.5, -0.5, EOS.rho0, kernel=kernel)
    np.testing.assert_array_equal(d[2], 0.0)


def test_isolated_particle_feels_only_gravity():
    one = np.array([0.0])
    d = rhs(make_scene(one, one, np.array([0.3]), one, np.array([1010.0]), np.array([2.5]), gravity=(0.5, -9.81),
                       diffusion="rusanov"))
    assert d[2][0] == 0.5 and d[3][0] == -9.81 and d[4][0] == 0.0


# ------------------------------------------------------------------------------------------ diffusion
@pytest.mark.parametrize("diffusion", ("rusanov", "delta"))
@pytest.mark.parametrize("kernel", KERNELS)
def test_diffusion_vanishes_for_uniform_density(diffusion, kernel):
    """rho_j - rho_i = 0 exactly, so the Rusanov flux and (with zero renormalised gradients) the delta-SPH
    term are exactly zero: drho equals the no-diffusion value, with random velocities."""
    x, y, u, v, _, mass = random_blob(5)
    rho = np.full(x.size, 1013.0)
    d_none = rhs(make_scene(x, y, u, v, rho, mass, kernel=kernel, diffusion="none"))
    d_diff = rhs(make_scene(x, y, u, v, rho, mass, kernel=kernel, diffusion=diffusion))
    np.testing.assert_allclose(d_diff[4], d_none[4], rtol=0, atol=1e-12 * np.abs(d_none[4]).max())
    np.testing.assert_allclose(d_diff[2:4], d_none[2:4], rtol=0, atol=0)


def _linear_field(x, y):
    a = np.array([0.3, -0.2])  # relative density gradient, 1/m: +-1.5 % over the blob
    return EOS.rho0 * (1.0 + a[0] * x + a[1] * y), EOS.rho0 * a


@pytest.mark.parametrize("kernel", KERNELS)
def test_renormalised_gradient_is_exact_for_a_linear_field(kernel):
    x, y, _, _, _, mass = random_blob(6)
    rho, grad = _linear_field(x, y)
    zeros = np.zeros(x.size)
    scene = make_scene(x, y, zeros, zeros, rho, mass, kernel=kernel, diffusion="delta")
    solver = Solver(scene)
    nb_ = solver.neighbourhood(0.0, np.stack((x, y, zeros, zeros, rho)))
    gx, gy = renormalised_density_gradient(nb_.particles, nb_.cells, solver.support, nb_.selection, 2)
    # everywhere, even at the free edge: L^-1 corrects the incomplete support exactly
    np.testing.assert_allclose(gx, grad[0], rtol=1e-9)
    np.testing.assert_allclose(gy, grad[1], rtol=1e-9)


@pytest.mark.parametrize("kernel", KERNELS)
def test_delta_term_vanishes_for_linear_density(kernel):
    """psi_ij = delta c0 eps (2 (rho_j - rho_i)/r - (<grad rho>_i + <grad rho>_j) . n_ij) = 0 for a linear field
    when the renormalised gradients are exact: drho(delta) = drho(none) to round-off in the interior.

    Scale of the term: delta c0 rho0 |a| ~ 1e2 kg/m^3/s; tolerance 1e-9 of it. The Rusanov flux on the same
    field is not zero (sum_j (rho_j - rho_i) r F V_j ~ the Laplacian of rho, zero, plus lattice
    irregularity), so the test can tell."""
    x, y, u, v, _, mass = random_blob(7)
    rho, grad = _linear_field(x, y)
    d_none = rhs(make_scene(x, y, u, v, rho, mass, kernel=kernel, diffusion="none"))
    d_delta = rhs(make_scene(x, y, u, v, rho, mass, kernel=kernel, diffusion="delta", delta=0.1))
    scale = 0.1 * EOS.c0 * np.linalg.norm(grad)
    support = (3.0 if kernel == "gaussian" else 2.0) * 1.33 * DX
    inner = interior(x, y, 1.2 * support)
    assert inner.sum() > 16
    np.testing.assert_allclose(d_delta[4][inner], d_none[4][inner], rtol=0, atol=1e-9 * scale)
    # the renormalised gradient is exact up to the free edge too, so the term vanishes everywhere
    np.testing.assert_allclose(d_delta[4], d_none[4], rtol=0, atol=1e-9 * scale)
    # not vacuous: particle-scale noise (+-1 %) on the field gives a large delta term (a quadratic field would
    # not: the delta-SPH flux is built to vanish to second order)
    rho_q = rho + 10.0 * np.random.default_rng(0).uniform(-1.0, 1.0, x.size)
    d_none_q = rhs(make_scene(x, y, u, v, rho_q, mass, kernel=kernel, diffusion="none"))
    d_delta_q = rhs(make_scene(x, y, u, v, rho_q, mass, kernel=kernel, diffusion="delta", delta=0.1))
    assert np.abs(d_delta_q[4][inner] - d_none_q[4][inner]).max() > 1e-1 * scale


def _hydrostatic_lattice(nx=12, ny=16, depth=None):
    depth = depth or ny * DX
    xs = (np.arange(nx) + 0.5) * DX
    ys = (np.arange(ny) + 0.5) * DX
    X, Y = np.meshgrid(xs, ys)
    x, y = X.ravel(), Y.ravel()
    column = HydrostaticColumn(depth=depth, rho0=EOS.rho0, c0=EOS.c0, gamma=EOS.gamma)
    return x, y, column.density(y)


@pytest.mark.parametrize("kernel", KERNELS)
def test_rusanov_vanishes_on_hydrostatic_field(kernel):
    """With gravity, psi_ij = c_ij (rho_j - rho_i - Delta rho_ij) with Delta rho_ij the EOS-exact hydrostatic
    difference (third-order series, relative error ~10 (g r / c^2)^3 ~ 1e-7): the flux vanishes on the exact
    weakly-compressible hydrostatic density (at rest, no walls). Without the correction (gravity off) the
    same field diffuses: the residual must be < 1e-5 of that."""
    x, y, rho = _hydrostatic_lattice()
    zeros = np.zeros(x.size)
    mass = rho * DX * DX
    d = rhs(make_scene(x, y, zeros, zeros, rho, mass, kernel=kernel, diffusion="rusanov", gravity=(0.0, -9.81)))
    d_nocorr = rhs(make_scene(x, y, zeros, zeros, rho, mass, kernel=kernel, diffusion="rusanov"))
    contrast = np.abs(d_nocorr[4]).max()
    assert contrast > 1.0
    assert np.abs(d[4]).max() < 1e-5 * contrast
    # uniform density under gravity is not hydrostatic: the corrected flux is not zero there
    rho_u = np.full(x.size, EOS.rho0)
    d_u = rhs(make_scene(x, y, zeros, zeros, rho_u, rho_u * DX * DX, kernel=kernel, diffusion="rusanov",
                         gravity=(0.0, -9.81)))
    assert np.abs(d_u[4]).max() > 0.1 * contrast


@pytest.mark.parametrize("kernel", KERNELS)
def test_hydrostatic_tank_ghosts_consistent_with_diffusion(kernel):
    """In a box with walls the ghost densities continue the hydrostatic field exactly (eos.hydrostatic_density),
    so the Rusanov flux still vanishes next to the walls and in the corners (< 1e-5 of the uncorrected flux,
    observed 5e-8). delta-SPH's ghost gradients use a first-order map: its flux is small, not zero (observed
    5e-3 of the flux without gravity; bound 3e-2)."""
    x, y, rho = _hydrostatic_lattice()
    zeros = np.zeros(x.size)
    mass = rho * DX * DX
    walls = box_walls(0.0, 12 * DX, 0.0, 2.0)
    for diffusion, bound in (("rusanov", 1e-5), ("delta", 3e-2)):
        d = rhs(make_scene(x, y, zeros, zeros, rho, mass, kernel=kernel, diffusion=diffusion, gravity=(0.0, -9.81),
                           walls=walls))
        d0 = rhs(make_scene(x, y, zeros, zeros, rho, mass, kernel=kernel, diffusion=diffusion, walls=walls))
        contrast = np.abs(d0[4]).max()
        assert contrast > 1.0
        assert np.abs(d[4]).max() < bound * contrast, diffusion


@pytest.mark.parametrize("kernel,tol", (("gaussian", 2e-3), ("wendland", 3e-2)))
def test_hydrostatic_tank_at_rest_is_balanced(kernel, tol):
    """Pressure gradient balances gravity below the free-surface layer, walls and corners included: the residual
    is the kernel's lattice error (observed 1.0e-3 g Gaussian, 2.1e-2 g Wendland) and the same next to the
    walls as in the middle (the mirror ghosts complete the support exactly)."""
    x, y, rho = _hydrostatic_lattice()
    zeros = np.zeros(x.size)
    d = rhs(make_scene(x, y, zeros, zeros, rho, rho * DX * DX, kernel=kernel, diffusion="rusanov",
                       gravity=(0.0, -9.81), walls=box_walls(0.0, 12 * DX, 0.0, 2.0)))
    support = (3.0 if kernel == "gaussian" else 2.0) * 1.33 * DX
    deep = y < y.max() - support
    assert np.abs(d[3][deep]).max() < tol * 9.81
    assert np.abs(d[2]).max() < 1e-10  # left-right symmetric
    near_wall = deep & ((x < support) | (x > 12 * DX - support) | (y < support))
    middle = deep & ~near_wall
    assert near_wall.sum() > 10 and middle.sum() > 4
    assert np.abs(d[3][near_wall]).max() == pytest.approx(np.abs(d[3][middle]).max(), rel=0.05, abs=1e-3 * tol)
    # the free-surface layer is not balanced (truncated support): the test sees walls missing as well
    d_nowall = rhs(make_scene(x, y, zeros, zeros, rho, rho * DX * DX, kernel=kernel, diffusion="rusanov",
                              gravity=(0.0, -9.81)))
    assert np.abs(d_nowall[3][deep]).max() > 0.2 * 9.81


# ------------------------------------------------------------------------------------------ features
def _small_particles(y0=0.3):
    x, y = lattice(6)
    y = y + y0
    rho = np.full(x.size, EOS.rho0)
    return x, y, np.zeros(x.size), np.zeros(x.size), rho, rho * DX * DX


def test_features_bare_scene():
    f = Features.from_scene(make_scene(*_small_particles(), diffusion="none"))
    assert f == Features(gravity=False, diffusion="none", hydrostatic_correction=False, viscosity=False,
                         walls=False, moving_walls=False, concave_corners=False, convex_corners=False)
    solver = Solver(make_scene(*_small_particles(), diffusion="none"))
    c = solver.coefficients
    assert solver.gravity is None and c.viscosity is None and c.delta is None and c.multiphase is None
    assert c.plain_gradient is None and c.density_floor == 0.0


def test_features_box_gravity_rusanov():
    scene = make_scene(*_small_particles(), walls=box_walls(-1.0, 1.0, 0.0, 2.0), gravity=(0.0, -9.81),
                       diffusion="rusanov")
    f = Features.from_scene(scene)
    assert f == Features(gravity=True, diffusion="rusanov", hydrostatic_correction=True, viscosity=False,
                         walls=True, moving_walls=False, concave_corners=True, convex_corners=False)
    assert f.as_dict()["diffusion"] == "rusanov"


def test_features_delta_viscosity():
    scene = make_scene(*_small_particles(), gravity=(0.0, -9.81), diffusion="delta", viscosity=0.05)
    f = Features.from_scene(scene)
    assert f == Features(gravity=True, diffusion="delta", hydrostatic_correction=False, viscosity=True,
                         walls=False, moving_walls=False, concave_corners=False, convex_corners=False)
    solver = Solver(scene)
    assert solver.coefficients.viscosity == pytest.approx(0.05 * scene.eps * EOS.c0 * EOS.rho0)
    assert solver.coefficients.delta == pytest.approx(0.1 * EOS.c0 * scene.eps)


def test_features_step_convex_corner():
    walls = [Wall((-1.0, 0.0), (0.0, 0.0), name="step_top"), Wall((0.0, 0.0), (0.0, -1.0), name="step_face")]
    f = Features.from_scene(make_scene(*_small_particles(), walls=walls, gravity=(0.0, -9.81)))
    assert f.convex_corners and f.walls and not f.concave_corners and not f.moving_walls


def test_features_moving_wall():
    walls = [Wall((-1.0, 0.0), (1.0, 0.0), motion=ConstantVelocity((0.0, 0.1)), name="pusher")]
    f = Features.from_scene(make_scene(*_small_particles(), walls=walls, diffusion="none"))
    assert f.moving_walls and f.walls and not f.concave_corners and not f.convex_corners and not f.gravity


def test_features_concave_needs_walls_within_reach():
    """Two non-parallel walls farther apart than two supports: no concave corner handling."""
    walls = [Wall((-1.0, 0.0), (1.0, 0.0)), Wall((5.0, 0.0), (5.0, 1.0))]
    assert not Features.from_scene(make_scene(*_small_particles(), walls=walls)).concave_corners
    parallel = [Wall((-1.0, 0.0), (1.0, 0.0)), Wall((1.0, 0.1), (-1.0, 0.1))]
    assert not Features.from_scene(make_scene(*_small_particles(y0=0.05), walls=parallel)).concave_corners


# ------------------------------------------------------------------------------------------ energy
def _drop_scene(viscosity=0.0, cfl=1.0, t_end=0.3, amplitude=0.5):
    """Circular drop, radius 0.5 m, dx 0.05 (316 particles), c0 = 20, u = A x, v = -A y, no gravity/walls."""
    dx, radius = 0.05, 0.5
    g = np.arange(-radius + 0.5 * dx, radius, dx)
    X, Y = np.meshgrid(g, g)
    keep = X**2 + Y**2 < radius**2
    x, y = X[keep], Y[keep]
    rho = np.full(x.size, 1000.0)
    return make_scene(x, y, amplitude * x, -amplitude * y, rho, rho * dx * dx, eos=EquationOfState(1000.0, 20.0, 7.0),
                      dx=dx, t_end=t_end, cfl=cfl, diffusion="none", viscosity=viscosity, output_interval=t_end / 10)


@pytest.fixture(scope="module")
def drop_runs():
    return {cfl: simulate(_drop_scene(cfl=cfl), progress=False) for cfl in (1.0, 0.5)}


def test_free_oscillation_conserves_energy(drop_runs):
    """The semi-discrete system conserves E = kinetic + internal exactly (test above), so the drift is RK4's.

    RK4 damps an oscillation of frequency w by (w dt)^6 / 144 per step; the fast (acoustic, w ~ c0/eps) modes
    hold little energy, and the observed drift at CFL 0.5 is ~2e-6 of the kinetic energy. Bound: 1e-4 of it
    (the brief's figure), 40x above what is observed and far below what a non-conservative term would give
    (viscosity alpha = 0.05 removes 14 % in the same time). Halving dt must shrink the drift by more than
    2^3 (observed ~26): it is a time-integration error, not a semi-discrete leak.
    """
    drifts = {}
    for cfl, result in drop_runs.items():
        assert result.stable
        energy = result.diagnostics["energy"]
        assert energy.columns == ["kinetic", "potential", "internal", "total"]
        vals = energy.values
        np.testing.assert_allclose(vals[:, 3], vals[:, 0] + vals[:, 1] + vals[:, 2], rtol=1e-14)
        np.testing.assert_array_equal(vals[:, 1], 0.0)  # no gravity
        kin0 = vals[0, 0]
        assert kin0 == pytest.approx(0.5 * 1000.0 * 0.25 * math.pi * 0.5**4 / 2, rel=0.02)  # rho A^2 pi R^4 / 4
        # energy is exchanged: kinetic goes down, internal up (the drop is being squeezed in x... then y)
        assert vals[:, 2].max() > 1e-4 * kin0
        assert abs(vals[-1, 0] - kin0) > 1e-4 * kin0
        drifts[cfl] = np.abs(vals[:, 3] - vals[0, 3]).max() / kin0
    assert drifts[0.5] < 1e-4
    assert drifts[1.0] < 1e-3
    assert drifts[1.0] > 8.0 * drifts[0.5]


def test_viscosity_dissipates_energy():
    result = simulate(_drop_scene(viscosity=0.05), progress=False)
    assert result.stable
    total = result.diagnostics["energy"].values[:, 3]
    kin0 = result.diagnostics["energy"].values[0, 0]
    assert np.all(np.diff(total) < 1e-6 * kin0)  # never gains energy
    assert total[-1] < total[0] - 0.02 * kin0


def _budget_run(diffusion, viscosity, motion=None, t_end=0.3):
    """Water at rest in a box with a wall pushed inwards: the energy budget must close."""
    from sphbench.run.runner import simulate
    from sphbench.core.walls import ConstantVelocity, Wall
    dx = 0.05
    xs = np.arange(0.5 * dx, 1.0, dx)
    ys = np.arange(0.5 * dx, 0.5, dx)
    p = Particles.lattice(xs, ys, dx, 1000.0)
    walls = [Wall((0.0, 0.0), (1.0, 0.0), name="bottom"), Wall((1.0, 0.0), (1.0, 2.0), name="right"),
             Wall((0.0, 2.0), (0.0, 0.0), motion=motion or ConstantVelocity((0.3, 0.0)), name="pusher")]
    scene = Scene(name="budget", particles=p, eos=EquationOfState(1000.0, 20.0, 7.0), dx=dx, t_end=t_end,
                  domain=(-0.5, 1.5, -0.5, 2.5), walls=walls, gravity=(0.0, -9.81),
                  scheme=Scheme(diffusion=diffusion, viscosity=viscosity, cfl=0.5), energy_budget=True)
    r = simulate(scene, progress=False)
    assert r.stable, r.diagnosis
    energy = r.diagnostics["energy"].values[:, 3]
    work = r.diagnostics["energy_budget"].values
    return energy, work


@pytest.mark.parametrize("diffusion,viscosity", [("none", 0.0), ("rusanov", 0.0), ("delta", 0.05)])
def test_energy_budget_closes(diffusion, viscosity):
    """dE/dt = walls' power + viscous power + diffusion power exactly (the fluid-fluid pressure pairs cancel
    in the sigma = 1 form); integrated with RK4's weights the residual is time-integration error only."""
    energy, work = _budget_run(diffusion, viscosity)
    pushed = work[-1, 0]
    assert pushed > 0  # the pusher does work on the water
    residual = np.abs(energy - energy[0] - work.sum(axis=1)).max()
    assert residual < 1e-3 * abs(pushed)
    if viscosity:
        assert work[-1, 1] < 0  # viscosity only dissipates
    if diffusion == "none":
        assert work[-1, 2] == 0.0
