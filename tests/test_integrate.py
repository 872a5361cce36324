"""Time integration (sphbench.core.integrate): RK4 order, the stability monitor and InstabilityError."""

import math

import numpy as np
import pytest

from sphbench.cases import get_case
from sphbench.core.eos import EquationOfState
from sphbench.core.integrate import InstabilityError, StabilityMonitor, rk4_step
from sphbench.run.runner import simulate
from sphbench.core.scene import Particles, Scene
from sphbench.core.scheme import Scheme
from sphbench.core.walls import WallSet, box_walls

N = 7  # particles in the toy (5, n) states


def integrate(derivatives, y0, t_end, steps):
    y = y0.copy()
    dt = t_end / steps
    t = 0.0
    for _ in range(steps):
        y = rk4_step(derivatives, t, y, dt)
        t += dt
    return y


def observed_orders(derivatives, y0, exact, t_end, steps):
    errors = [np.abs(integrate(derivatives, y0, t_end, s) - exact).max() for s in steps]
    return np.log2(np.array(errors[:-1]) / np.array(errors[1:])), errors


def test_rk4_fourth_order_decay():
    """y' = -y on a (5, n) state: the error ratio when halving dt is 16 (observed order in [3.8, 4.2])."""
    y0 = np.arange(1.0, 5 * N + 1).reshape(5, N)

    def decay(t, y):
        return -y, None

    orders, errors = observed_orders(decay, y0, y0 * math.exp(-1.0), 1.0, (5, 10, 20, 40))
    assert np.all((orders > 3.8) & (orders < 4.2)), orders
    assert errors[-1] < 1e-7 * np.abs(y0).max()


def test_rk4_fourth_order_oscillators():
    """Harmonic oscillators in the SPH row layout: x' = u, u' = -w^2 x and y' = v, v' = -w'^2 y per particle,
    rho' = -lambda rho; different frequencies per particle."""
    rng = np.random.default_rng(0)
    w = rng.uniform(1.0, 3.0, N)
    w2 = rng.uniform(0.5, 2.0, N)
    lam = 0.7
    x0, y0 = rng.normal(size=N), rng.normal(size=N)
    u0, v0 = rng.normal(size=N), rng.normal(size=N)
    state0 = np.stack((x0, y0, u0, v0, np.full(N, 1000.0)))

    def rhs(t, s):
        x, y, u, v, rho = s
        return np.stack((u, v, -w**2 * x, -w2**2 * y, -lam * rho)), None

    T = 2.0
    exact = np.stack((x0 * np.cos(w * T) + u0 / w * np.sin(w * T),
                      y0 * np.cos(w2 * T) + v0 / w2 * np.sin(w2 * T),
                      -x0 * w * np.sin(w * T) + u0 * np.cos(w * T),
                      -y0 * w2 * np.sin(w2 * T) + v0 * np.cos(w2 * T),
                      np.full(N, 1000.0 * math.exp(-lam * T))))
    # per row (the density row's scale would hide the oscillators'); w dt <= 0.15: in the asymptotic range
    for row in range(5):
        errors = [np.abs(integrate(rhs, state0, T, s)[row] - exact[row]).max() for s in (40, 80, 160)]
        orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
        assert np.all((orders > 3.8) & (orders < 4.2)), (row, orders)


def test_rk4_fourth_order_time_dependent():
    """y' = cos(t) y, y = exp(sin t): fourth order only if the stages are evaluated at t, t + dt/2, t + dt."""
    y0 = np.ones((5, N))

    def rhs(t, y):
        return math.cos(t) * y, None

    orders, _ = observed_orders(rhs, y0, np.full((5, N), math.exp(math.sin(2.0))), 2.0, (10, 20, 40, 80))
    assert np.all((orders > 3.8) & (orders < 4.2)), orders


def test_rk4_step_exact_for_cubic_and_does_not_mutate():
    """RK4 integrates y' = t^3 exactly (quadrature of order 4 is Simpson: exact for cubics)."""
    y0 = np.zeros((5, N))
    before = y0.copy()
    y1 = rk4_step(lambda t, y: (np.full_like(y, t**3), None), 1.0, y0, 0.5)
    np.testing.assert_allclose(y1, (1.5**4 - 1.0) / 4.0, rtol=1e-14)
    np.testing.assert_array_equal(y0, before)
    assert y1 is not y0


# --------------------------------------------------------------------------------------- stability monitor
DX = 0.05


def monitor_scene():
    xs = (np.arange(4) + 0.5) * DX
    p = Particles.lattice(xs, xs, DX, 1000.0)
    scene = Scene(name="mon", particles=p, eos=EquationOfState(1000.0, 20.0, 7.0), dx=DX, t_end=1.0,
                  domain=(-0.5, 1.5, -0.5, 1.5), walls=box_walls(0.0, 1.0, 0.0, 1.0), gravity=(0.0, -9.81),
                  scheme=Scheme(density_band=(0.8, 1.2), max_mach=0.4))
    return scene, StabilityMonitor(scene, WallSet(scene.walls))


def good_state(scene):
    p = scene.particles
    return np.stack((p.x, p.y, p.u, p.v, p.rho)).copy()


def test_monitor_accepts_a_good_state():
    scene, monitor = monitor_scene()
    state = good_state(scene)
    before = state.copy()
    monitor.check(state, 3, 0.1)                  # no error on a state inside every limit,
    np.testing.assert_array_equal(state, before)  # which the monitor only reads;
    state[4, 0] = 1000.0 * 1.21                   # the same state one density past the band is refused, so
    with pytest.raises(InstabilityError):         # the acceptance is not a monitor that accepts everything
        monitor.check(state, 3, 0.1)


def _raises(monitor, state, step=7, t=0.35, previous=None):
    with pytest.raises(InstabilityError) as info:
        monitor.check(state, step, t, previous, t - 0.01)
    err = info.value
    assert err.step == step and err.time == t
    msg = str(err)
    assert f"step {step}" in msg and "t = 0.35 s" in msg
    assert f"particle {err.particle}" in msg
    return err


@pytest.mark.parametrize("row", range(5))
def test_monitor_nan(row):
    scene, monitor = monitor_scene()
    state = good_state(scene)
    state[row, 5] = np.nan
    err = _raises(monitor, state)
    assert err.what == "non-finite value"
    assert err.particle == 5
    if row >= 2:  # position is reported as it was
        assert err.position == pytest.approx((state[0, 5], state[1, 5]))
        assert f"position ({state[0, 5]:.6g}, {state[1, 5]:.6g}) m" in str(err)
    d = err.to_dict()
    assert set(d) >= {"what", "particle", "position", "step", "time", "value", "limit", "message"}


@pytest.mark.parametrize("ratio", (0.79, 1.21, 2.0))
def test_monitor_density_band(ratio):
    scene, monitor = monitor_scene()
    state = good_state(scene)
    state[4, 9] = 1000.0 * ratio
    err = _raises(monitor, state)
    assert err.what.startswith("density outside the allowed band")
    assert err.particle == 9
    assert err.value == pytest.approx(ratio)
    assert err.limit == [0.8, 1.2]
    assert err.position == pytest.approx((state[0, 9], state[1, 9]))
    assert "allowed [0.8, 1.2]" in str(err)
    # just inside the band is fine
    state[4, 9] = 1000.0 * (1.19 if ratio > 1 else 0.81)
    monitor.check(state, 7, 0.35)


def test_monitor_speed():
    scene, monitor = monitor_scene()
    state = good_state(scene)
    state[2, 2] = 6.0
    state[3, 2] = 6.0  # |u| = 8.49 > 0.4 * 20
    err = _raises(monitor, state)
    assert "Mach" in err.what and err.particle == 2
    assert err.value == pytest.approx(math.hypot(6, 6) / 20.0)


@pytest.mark.parametrize("where,over", (((2.0, 0.5), "'right' at x = 1 m (its top, y = 1 m)"), ((0.5, -0.6), None),
                                        ((-0.6, 0.2), "'left' at x = 0 m (its top, y = 1 m)"), ((0.5, 1.7), None)))
def test_monitor_particle_outside_domain(where, over):
    """Out of the open box beside a side wall it went over that wall's top; below the floor (whose ends are
    the corners) or above the tank it just left the domain."""
    scene, monitor = monitor_scene()
    state = good_state(scene)
    state[0, 4], state[1, 4] = where
    err = _raises(monitor, state)
    assert err.what == ("particle left the domain" if over is None else
                        f"particle overtopped the wall {over} and left the domain")
    assert err.particle == 4
    assert err.position == pytest.approx(where)


def test_a_closed_box_is_never_overtopped():
    from sphbench.core.integrate import overtopped_wall
    closed = box_walls(0.0, 1.0, 0.0, 1.0, top=True)
    assert all(overtopped_wall(closed, *where) is None for where in ((2.0, 0.5), (-0.6, 0.2), (0.5, 1.7)))
    wall, end = overtopped_wall(box_walls(0.0, 1.0, 0.0, 1.0), 2.0, 0.5)
    assert wall.name == "right" and end == (1.0, 1.0)
    # round the free end of a floor (the jet's symmetry plane) is not over a wall's top
    from sphbench.core.walls import Wall
    floor = [Wall((-1.0, 0.0), (2.0, 0.0), name="symmetry")]
    assert overtopped_wall(floor, 0.5, -0.6) is None and overtopped_wall(floor, 0.5, 0.6) is None


@pytest.mark.parametrize("where,wall", (((0.5, -0.04), "bottom"), ((1.03, 0.5), "right"), ((-0.1, 0.3), "left")))
def test_monitor_particle_behind_wall(where, wall):
    scene, monitor = monitor_scene()
    previous = good_state(scene)
    state = previous.copy()
    state[0, 11], state[1, 11] = where
    # without the state before the step there is nothing to cross from: the initial check ignores walls
    monitor.check(state, 7, 0.35)
    err = _raises(monitor, state, previous=previous)
    assert err.what == f"particle crossed wall {wall!r}"
    assert err.particle == 11
    assert err.position == pytest.approx(where)
    assert wall in str(err)


def test_monitor_tolerates_and_reflects_a_graze():
    """Less than wall_tolerance * dx behind a wall is not fatal; reflect() mirrors the particle back."""
    scene, monitor = monitor_scene()
    previous = good_state(scene)
    state = previous.copy()
    depth = 0.4 * scene.scheme.wall_tolerance * DX
    state[1, 0] = -depth
    state[3, 0] = -0.3
    monitor.check(state, 1, 0.01, previous, 0.0)  # within the tolerance: no error
    count, energy = monitor.reflect(state, 0.01, previous, 0.0, scene.particles.mass)
    assert state[1, 0] == pytest.approx(depth)
    assert state[3, 0] == pytest.approx(0.3)
    assert count == 1
    # elastic at a fixed wall: the speed is kept, the particle rises by 2 depth in the gravity field
    assert energy == pytest.approx(scene.particles.mass[0] * -scene.gravity[1] * 2.0 * depth, rel=1e-9)


# --------------------------------------------------------------------------------------- a run that blows up
@pytest.fixture(scope="module")
def hydrostatic_cfl2():
    case = get_case("hydrostatic")
    params = case.resolve({"dx": 0.1, "cfl": 2.0, "t_end": 2.0})
    return simulate(case.build(params), progress=False)


def test_cfl2_hydrostatic_goes_unstable(hydrostatic_cfl2):
    """Classical RK4 is stable only up to |lambda dt| = 2.83 on the imaginary axis; at CFL = dt c0 / eps = 2 the
    fastest acoustic modes of the column leave that region (observed: Mach 13 at step 9), and the monitor must
    catch it: stable False and a filled diagnosis, not an exception or garbage."""
    r = hydrostatic_cfl2
    assert r.stable is False
    diag = r.diagnosis
    assert isinstance(diag, dict)
    for key in ("what", "particle", "position", "step", "time"):
        assert diag[key] is not None, key
    assert isinstance(diag["what"], str) and diag["what"]
    assert diag["step"] > 0
    assert 0 <= diag["particle"] < r.particles
    assert len(diag["position"]) == 2 and all(math.isfinite(c) for c in diag["position"])
    assert 0.0 < diag["time"] < 2.0
    assert diag["message"].startswith(f"unstable at step {diag['step']}")
    # the result holds the last good state, from before the failed step
    assert r.steps == diag["step"] - 1
    assert r.t_reached < diag["time"]
    assert np.all(np.isfinite(r.final_state["rho"]))


def test_cfl1_hydrostatic_is_stable():
    """The same case at CFL 1 for a short time stays stable: the CFL-2 failure is the time step's."""
    case = get_case("hydrostatic")
    params = case.resolve({"dx": 0.1, "cfl": 1.0, "t_end": 0.3})
    r = simulate(case.build(params), progress=False)
    assert r.stable and r.diagnosis is None
    assert r.t_reached == pytest.approx(0.3)


def test_diagnosis_names_the_scene_particle(hydrostatic_cfl2):
    """The failing particle, looked up in the scene, must be the one near the reported position (the column
    blows up at t = 0.05 s, particles have moved by far less than dx)."""
    case = get_case("hydrostatic")
    scene = case.build(case.resolve({"dx": 0.1, "cfl": 2.0, "t_end": 2.0}))
    diag = hydrostatic_cfl2.diagnosis
    k = diag["particle"]
    assert math.hypot(scene.particles.x[k] - diag["position"][0], scene.particles.y[k] - diag["position"][1]) < 0.1


def test_every_step_sees_c_contiguous_state(monkeypatch):
    """The loop re-sorts the particles (state[:, perm] is Fortran-ordered): every RK4 step must still get
    C-contiguous rows, else every kernel runs on strided memory and is compiled a second time in the loop."""
    import sphbench.run.runner as runner
    import sphbench.run.steppers as steppers
    layouts = []

    def step(derivatives, t, state, dt):
        layouts.append(state.flags.c_contiguous)
        return rk4_step(derivatives, t, state, dt)

    monkeypatch.setattr(steppers, "rk4_step", step)
    case = get_case("hydrostatic")
    params = case.resolve({"dx": 0.1, "t_end": 0.1})
    scene = case.build(params)
    result = runner.simulate(scene, progress=False)
    assert result.steps > scene.scheme.reorder_every   # at least two re-sorts
    assert layouts and all(layouts)


@pytest.mark.parametrize("case_name,overrides", [
    ("soliton", {"dx": 0.0166, "t_end": 0.06}),                                        # a moving piston
    ("hydrostatic2", {"dx": 0.1, "t_end": 0.04, "interface": "chen", "reinit_every": 3}),   # in-place re-init
])
def test_an_output_neighbourhood_reused_by_the_next_step_changes_no_bit(monkeypatch, case_name, overrides):
    """The step after an output starts from the state the output read: its first stage takes the output's
    neighbourhood instead of building it again. Same run with the reuse switched off: every bit the same,
    with outputs at every step, re-sorts (a new state array) and density re-initialisations (written in place
    into the state before the output reads it)."""
    import sphbench.run.runner as runner
    from sphbench.core.solver import Solver
    case = get_case(case_name)

    def run():
        scene = case.build(case.resolve(overrides))
        scene.output_interval = 0.1 * scene.time_step()
        return runner.simulate(scene, progress=False), scene.scheme.reorder_every

    taken = []
    take = Solver._take_kept

    def counted(self, t, state):
        nbh = take(self, t, state)
        taken.append(nbh is not None)
        return nbh

    monkeypatch.setattr(Solver, "_take_kept", counted)
    reused, reorder_every = run()
    assert sum(taken) == reused.steps - math.ceil(reused.steps / reorder_every)   # all but the re-sorts' steps
    monkeypatch.setattr(Solver, "_take_kept", lambda self, t, state: None)
    rebuilt, _ = run()
    assert reused.steps == rebuilt.steps
    for name, values in reused.final_state.items():
        np.testing.assert_array_equal(values, rebuilt.final_state[name], err_msg=name)
    for name, series in reused.probes.items():
        np.testing.assert_array_equal(series.values, rebuilt.probes[name].values, err_msg=name)
