"""Several phases (sphbench.core.phases and the multi-phase right-hand side): per-phase EOS, no diffusion across
phases, the cohesion term, Chen et al.'s plain gradient and density re-initialisation, ghosts of each phase,
and the interphase force on a flat interface."""

import math

import numpy as np
import pytest

from sphbench.core.eos import EquationOfState
from sphbench.core.features import Features
from sphbench.core.phases import (Phase, densities, eos_table, phase_density, phase_internal_energy,
                             phase_thermodynamic_pressure, sound_speed_for_background)
from sphbench.run.probes import ProbeContext, InterphaseForce
from sphbench.core.scene import Particles, Scene, SceneError
from sphbench.core.scheme import Scheme
from sphbench.core.solver import Solver
from sphbench.core.walls import box_walls

WATER = EquationOfState(rho0=1000.0, c0=30.0, gamma=7.0)
AIR = EquationOfState(rho0=1.29, c0=sound_speed_for_background(1000.0 * 30.0 ** 2 / 7.0, 1.29, 1.4), gamma=1.4)
DX = 0.05


def two_phase_scene(x, y, phase, rho, *, u=None, v=None, cohesion=0.0, diffusion="none", viscosity=0.0,
                    walls=(), gravity=(0.0, 0.0), pressure_gradient="symmetric", eos_air=AIR):
    n = x.size
    u = np.zeros(n) if u is None else u
    v = np.zeros(n) if v is None else v
    phases = (Phase("water", WATER), Phase("air", eos_air, cohesion=cohesion))
    return Scene(name="test", particles=Particles(x, y, u, v, rho, rho * DX * DX, phase), eos=WATER, dx=DX,
                 t_end=1.0, domain=(-5.0, 5.0, -5.0, 5.0), walls=list(walls), gravity=gravity,
                 scheme=Scheme(diffusion=diffusion, viscosity=viscosity, pressure_gradient=pressure_gradient),
                 phases=phases)


def lattice(nx, ny, x0=0.0, y0=0.0):
    gx, gy = np.meshgrid(x0 + (np.arange(nx) + 0.5) * DX, y0 + (np.arange(ny) + 0.5) * DX)
    return gx.ravel(), gy.ravel()


def fluid_pressures(scene):
    """The pressures the pair sums use, in the scene's particle order."""
    p = scene.particles
    nb_ = Solver(scene).neighbourhood(0.0, np.stack((p.x, p.y, p.u, p.v, p.rho)))
    return nb_.p[nb_.rank]


def derivatives(scene):
    p = scene.particles
    return Solver(scene).derivatives(0.0, np.stack((p.x, p.y, p.u, p.v, p.rho)))


def test_equal_background_pressure_gives_the_sound_speeds_of_the_cases():
    # hydrostatic2: c_w = 30 m/s, rho_air 1.29 -> 373.5 m/s; Colagrossi & Landrini: 34.27 -> 484.6 m/s
    assert AIR.c0 == pytest.approx(373.54, abs=0.01)
    p0 = 1000.0 * 34.27 ** 2 / 7.0
    assert sound_speed_for_background(p0, 1.0, 1.4) == pytest.approx(484.65, abs=0.01)
    assert Phase("air", AIR).background_pressure == pytest.approx(Phase("water", WATER).background_pressure)


def test_phase_validation_names_the_parameter():
    with pytest.raises(ValueError, match="cohesion"):
        Phase("air", AIR, cohesion=2.0)
    with pytest.raises(ValueError, match="name"):
        Phase("", AIR)


def test_scene_checks_phase_indices_and_budget():
    x, y = lattice(4, 4)
    rho = np.full(x.size, 1000.0)
    with pytest.raises(SceneError, match=r"particles.phase must be in \[0, 1\]"):
        two_phase_scene(x, y, np.full(x.size, 2), rho)
    phases = (Phase("water", WATER), Phase("air", AIR, cohesion=0.1))
    with pytest.raises(SceneError, match="energy_budget"):
        Scene(name="t", particles=Particles(x, y, 0 * x, 0 * x, rho, rho, np.zeros(x.size)), eos=WATER, dx=DX,
              t_end=1.0, domain=(-5, 5, -5, 5), phases=phases, energy_budget=True)


def test_per_phase_eos_and_the_cohesion_shift():
    phases = (Phase("water", WATER), Phase("air", AIR, cohesion=0.2))
    table = eos_table(phases)
    rho = np.array([1001.0, 1.3])
    p = fluid_pressures(two_phase_scene(np.array([0.0, 1.0]), np.zeros(2), np.array([0, 1]), rho, cohesion=0.2))
    # the pair sums see each phase's Tait law
    assert p[0] == pytest.approx(WATER.pressure(1001.0), rel=1e-14)
    assert p[1] == pytest.approx(AIR.pressure(1.3), rel=1e-14)
    # the thermodynamic pressure carries -a rho^2, a rho0^2 = 0.2 P0, and its inverse gives the rest density
    a = phases[1].cohesion_coefficient
    assert a * AIR.rho0 ** 2 == pytest.approx(0.2 * phases[1].background_pressure)
    assert phase_thermodynamic_pressure(1.3, table, 1) == pytest.approx(AIR.pressure(1.3) - a * 1.3 ** 2)
    for pressure in (0.0, 100.0, 5e4):
        rho_rest = phase_density(pressure, table, 1)
        assert phase_thermodynamic_pressure(rho_rest, table, 1) == pytest.approx(pressure, abs=1e-8)
    np.testing.assert_allclose(densities(np.array([200.0, 200.0]), np.array([0, 1]), table),
                               [WATER.density(200.0), phase_density(200.0, table, 1)])


def test_internal_energy_is_the_integral_of_the_thermodynamic_pressure():
    table = eos_table((Phase("water", WATER), Phase("air", AIR, cohesion=0.3)))
    for k, rho in ((0, 1003.0), (1, 1.31)):
        h = 1e-6 * rho
        de = (phase_internal_energy(rho + h, table, k) - phase_internal_energy(rho - h, table, k)) / (2 * h)
        assert de == pytest.approx(phase_thermodynamic_pressure(rho, table, k) / rho ** 2, rel=1e-6)


def test_density_floor_keeps_the_pressure_from_going_negative():
    x, y, rho = np.array([0.0, 1.0]), np.zeros(2), np.array([990.0, 1010.0])
    scene = Scene(name="t", particles=Particles(x, y, 0 * x, 0 * x, rho, rho * DX * DX), eos=WATER, dx=DX,
                  t_end=1.0, domain=(-5, 5, -5, 5), scheme=Scheme(density_floor=1.0))
    p = fluid_pressures(scene)
    assert p[0] == 0.0 and p[1] == pytest.approx(WATER.pressure(1010.0))


def test_features_follow_the_scene():
    x, y = lattice(6, 6)
    phase = (y > 0.15).astype(int)
    rho = np.where(phase == 0, 1000.0, 1.29)
    f = Features.from_scene(two_phase_scene(x, y, phase, rho, cohesion=0.1, pressure_gradient="plain"))
    assert f.multiphase and f.cohesion and f.plain_gradient and not f.density_reinit
    single = Scene(name="t", particles=Particles(x, y, 0 * x, 0 * x, rho * 0 + 1000.0, rho * 0 + 2.5), eos=WATER,
                   dx=DX, t_end=1.0, domain=(-5, 5, -5, 5))
    g = Features.from_scene(single)
    assert not (g.multiphase or g.cohesion or g.plain_gradient)
    assert Solver(single).phase is None


def test_no_density_diffusion_across_phases():
    # water under air at rest, each at its own uniform density, no gravity: the continuity term vanishes, and a
    # Rusanov flux across the interface would be c (rho_air - rho_water), three orders above round-off
    x, y = lattice(12, 12)
    phase = (y > 0.3).astype(int)
    rho = np.where(phase == 0, 1000.5, 1.2905)
    d, _ = derivatives(two_phase_scene(x, y, phase, rho, diffusion="rusanov"))
    assert np.abs(d[4]).max() < 1e-9


@pytest.mark.parametrize("cohesion, viscosity, gradient", [(0.0, 0.0, "symmetric"), (0.3, 0.5, "symmetric"),
                                                           (0.3, 0.5, "plain")])
def test_pair_forces_conserve_momentum(cohesion, viscosity, gradient):
    rng = np.random.default_rng(3)
    x, y = lattice(12, 12)
    x = x + rng.uniform(-0.2, 0.2, x.size) * DX
    y = y + rng.uniform(-0.2, 0.2, x.size) * DX
    phase = rng.integers(0, 2, x.size)
    rho = np.where(phase == 0, 1000.0, 1.29) * (1.0 + 0.01 * rng.uniform(-1, 1, x.size))
    u, v = rng.normal(0, 0.3, x.size), rng.normal(0, 0.3, x.size)
    scene = two_phase_scene(x, y, phase, rho, u=u, v=v, cohesion=cohesion, viscosity=viscosity,
                            pressure_gradient=gradient)
    d, _ = derivatives(scene)
    m = scene.particles.mass
    force = np.array([m @ d[2], m @ d[3]])
    scale = np.abs(m * d[2]).sum() + np.abs(m * d[3]).sum()
    if gradient == "symmetric":
        assert np.abs(force).max() < 1e-12 * scale
    else:  # the plain gradient is not antisymmetric (Chen et al.'s price for keeping P_i out of the sum)
        assert np.abs(force).max() > 1e-6 * scale


def test_cohesion_pulls_particles_of_its_phase_together():
    # two air particles at rest at rho0 (zero pressure) in an air-only neighbourhood: only cohesion acts
    x = np.array([0.0, 0.8 * DX])
    y = np.zeros(2)
    phase = np.array([1, 1])
    rho = np.full(2, AIR.rho0)
    d0, _ = derivatives(two_phase_scene(x, y, phase, rho))
    d1, _ = derivatives(two_phase_scene(x, y, phase, rho, cohesion=0.2))
    assert np.abs(d0[2:4]).max() == 0.0
    assert d1[2, 0] > 0.0 > d1[2, 1]   # towards each other
    # and the water does not feel it
    d2, _ = derivatives(two_phase_scene(x, y, np.array([0, 0]), np.full(2, 1000.0), cohesion=0.2))
    assert np.abs(d2[2:4]).max() == 0.0


def test_plain_gradient_uses_the_neighbour_pressure_only():
    x = np.array([0.0, 0.9 * DX])
    y = np.zeros(2)
    phase = np.array([0, 0])
    rho = np.array([1002.0, 1001.0])
    sym, _ = derivatives(two_phase_scene(x, y, phase, rho))
    plain, _ = derivatives(two_phase_scene(x, y, phase, rho, pressure_gradient="plain"))
    p = WATER.pressure(rho)
    # a_0 ~ (p_0 + p_1) in the sigma = 1 form, ~ p_1 in the plain form
    assert plain[2, 0] / sym[2, 0] == pytest.approx(p[1] / (p[0] + p[1]), rel=1e-12)


def test_density_reinitialisation_keeps_a_uniform_pressure_state():
    # water under air at one common pressure: every neighbour's density through the particle's own EOS is the
    # particle's density, so the Shepard average returns it, across the interface as well
    x, y = lattice(12, 12)
    phase = (y > 0.3).astype(int)
    pressure = 500.0
    table = eos_table((Phase("water", WATER), Phase("air", AIR)))
    rho = densities(np.full(x.size, pressure), phase, table)
    scene = two_phase_scene(x, y, phase, rho)
    p = scene.particles
    new = Solver(scene).reinitialised_density(0.0, np.stack((p.x, p.y, p.u, p.v, p.rho)))
    np.testing.assert_allclose(new, rho, rtol=1e-12)


def test_ghosts_take_the_density_law_of_their_source_phase():
    x, y = lattice(8, 8)
    phase = (y > 0.2).astype(int)
    rho = np.where(phase == 0, 1000.0, 1.29)
    scene = two_phase_scene(x, y, phase, rho, walls=box_walls(0.0, 8 * DX, 0.0, 8 * DX, top=True),
                            gravity=(0.0, -9.81))
    p = scene.particles
    nb_ = Solver(scene).neighbourhood(0.0, np.stack((p.x, p.y, p.u, p.v, p.rho)))
    ghosts = nb_.order >= x.size
    src = nb_.ghost_source[nb_.order[ghosts] - x.size]
    np.testing.assert_array_equal(nb_.phase[ghosts], phase[src])
    # a ghost's density differs from its source's by the hydrostatic change of the source's phase across the
    # mirror distance (< 2 radii): g 2 r / c^2 relative, 2.8e-5 in the air, 4.4e-3 in the water
    rel = np.abs(nb_.rho[ghosts] / rho[src] - 1.0)
    radius = Solver(scene).radius
    for k, eos in ((1, AIR), (0, WATER)):
        bound = 9.81 * 2.0 * radius / eos.c0 ** 2
        assert 0.3 * bound < rel[phase[src] == k].max() < 1.01 * bound


def test_interphase_force_of_a_flat_interface_is_minus_p_times_width():
    # water under air at one pressure P in a slip-walled strip: F_air->water = -2 P sum grad W V V = -P L,
    # the half-kernel integral (the ghosts complete both phases' support at the side walls)
    nx, ny = 20, 24
    x, y = lattice(nx, ny)
    phase = (y > 0.5 * ny * DX).astype(int)
    pressure = 300.0
    table = eos_table((Phase("water", WATER), Phase("air", AIR)))
    rho = densities(np.full(x.size, pressure), phase, table)
    width = nx * DX
    scene = two_phase_scene(x, y, phase, rho, walls=box_walls(0.0, width, 0.0, ny * DX, top=True))
    p = scene.particles
    state = np.stack((p.x, p.y, p.u, p.v, p.rho))
    solver = Solver(scene)
    ctx = ProbeContext.of(0.0, state, solver.neighbourhood(0.0, state), solver)
    fx, fy = InterphaseForce("f", on_phase=0, by_phase=1).evaluate(ctx)
    assert fy == pytest.approx(-pressure * width, rel=1e-3)
    assert abs(fx) < 1e-9 * pressure * width


def test_interphase_force_needs_phases():
    x, y = lattice(4, 4)
    single = Scene(name="t", particles=Particles(x, y, 0 * x, 0 * x, x * 0 + 1000.0, x * 0 + 2.5), eos=WATER,
                   dx=DX, t_end=1.0, domain=(-5, 5, -5, 5))
    p = single.particles
    state = np.stack((p.x, p.y, p.u, p.v, p.rho))
    solver = Solver(single)
    with pytest.raises(ValueError, match="several phases"):
        InterphaseForce("f", 0, 1).evaluate(ProbeContext.of(0.0, state, solver.neighbourhood(0.0, state), solver))


def test_single_phase_scene_is_unchanged_by_an_identical_second_phase():
    # the same fluid split into two phase labels, no diffusion: the right-hand side must not change
    rng = np.random.default_rng(5)
    x, y = lattice(10, 10)
    x = x + rng.uniform(-0.2, 0.2, x.size) * DX
    rho = 1000.0 * (1.0 + 0.01 * rng.uniform(-1, 1, x.size))
    u = rng.normal(0, 0.3, x.size)
    phase = rng.integers(0, 2, x.size)
    two = two_phase_scene(x, y, phase, rho, u=u, eos_air=WATER, viscosity=0.1)
    one = Scene(name="t", particles=Particles(x, y, u, 0 * x, rho, rho * DX * DX), eos=WATER, dx=DX, t_end=1.0,
                domain=(-5, 5, -5, 5), gravity=(0.0, 0.0), scheme=Scheme(diffusion="none", viscosity=0.1))
    d2, _ = derivatives(two)
    d1, _ = derivatives(one)
    np.testing.assert_allclose(d2, d1, rtol=1e-12, atol=1e-12 * np.abs(d1).max())
    assert math.isfinite(d2.sum())
