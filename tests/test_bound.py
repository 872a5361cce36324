"""The solver's kernels called past numba's typing (``core.bound``) and the terms record built once per scene
(``records.SceneTerms``): the same results as the plain calls, whatever array the caller hands the solver."""

from collections import namedtuple

import numba as nb
import numpy as np
import pytest

from sphbench.cases import get_case
from sphbench.core.bound import Bound
from sphbench.core.records import EVALUATION_FIELDS, SceneTerms, Terms, Visibility
from sphbench.core.solver import Solver

Pairs = namedtuple("Pairs", "a b")


@nb.njit(cache=True)
def _weighted_sum(pairs, weight):
    return (pairs.a * weight + pairs.b).sum()


def test_a_bound_kernel_returns_what_the_dispatcher_does_and_keeps_its_first_types():
    pairs = Pairs(np.arange(4.0), np.ones(4))
    bound = Bound(_weighted_sum)
    assert bound(pairs, 2.0) == _weighted_sum(pairs, 2.0) == 16.0
    assert bound(Pairs(np.zeros(3), np.full(3, 0.5)), 7.0) == 1.5   # other arrays of the same types
    assert bound.signature == (nb.typeof(pairs), nb.types.float64)


def _scene(name, **overrides):
    case = get_case(name)
    return case.build(case.resolve({**case.ladder("ci")[0], **overrides}))


@pytest.mark.parametrize("name, overrides", [("dambreak", {"kernel": "wendland", "viscosity": 0.05}),
                                             ("hydrostatic", {"diffusion": "delta"}),
                                             ("hydrostatic2", {})])
def test_the_solver_reads_any_layout_and_precision_of_the_state_as_float64_rows(name, overrides):
    """The bound kernels take C-ordered float64 rows (the types of their first call): a state in another layout
    or precision must reach them as such rows, first or later, and give the same bits as those rows."""
    scene = _scene(name, **overrides)
    p = scene.particles
    rows = np.stack((p.x, p.y, p.u, p.v, p.rho)).astype(np.float64)
    rows[2] += 1e-3 * np.sin(37.0 * rows[0])   # every term nonzero
    expected, _ = Solver(scene).derivatives(0.0, rows)
    solver = Solver(scene)
    fortran = np.asfortranarray(rows)   # its rows strided: not the layout the first call typed
    strided = np.zeros((5, 2 * p.count))[:, ::2]
    strided[:] = rows
    single = rows.astype(np.float32)
    for state, exact in ((rows, rows), (fortran, rows), (strided, rows), (single, single.astype(np.float64))):
        got, _ = solver.derivatives(0.0, state)
        want = expected if exact is rows else Solver(scene).derivatives(0.0, exact)[0]
        assert np.array_equal(got, want)


def _coefficients(name, **overrides):
    """A case's scheme coefficients and EOS rows, as its solver holds them."""
    solver = Solver(_scene(name, **overrides))
    return solver.coefficients, solver.eos_table


def test_scene_terms_carry_every_coefficient_and_an_evaluations_arrays_by_name():
    coefficients, table = _coefficients("dambreak", viscosity=0.05, diffusion="delta")
    made = SceneTerms(coefficients, table, (0.0, -9.81), True).of(
        np.ones(3), (np.zeros(3), np.full(3, 2.0)), Visibility(np.zeros(2, np.int64), np.full(3, -1)), None)
    assert isinstance(made, Terms) and made._fields[:len(EVALUATION_FIELDS)] == EVALUATION_FIELDS
    for name in Terms._fields:
        if hasattr(coefficients, name):
            assert getattr(made, name) is getattr(coefficients, name), name
    assert (made.gx, made.gy, made.budget, made.table) == (0.0, -9.81, True, table)
    assert made.sound_speed.sum() == 3.0 and made.grad_y.sum() == 6.0 and made.tags.sum() == -3
    assert made.phase is None and made.cohesion is None and made.pair_viscosity is None
    bare = SceneTerms(coefficients, table).of()
    assert all(getattr(bare, name) is None for name in EVALUATION_FIELDS + ("gx", "gy", "budget"))


def test_scene_terms_of_several_phases_move_the_viscosity_into_each_pair_of_phases():
    coefficients, table = _coefficients("hydrostatic2", viscosity=0.05)
    phase = np.array([0, 1, 1])
    made = SceneTerms(coefficients, table).of(phase=phase)
    per_phase = coefficients.multiphase
    assert made.viscosity == 1.0 and coefficients.viscosity != 1.0
    assert made.pair_viscosity is per_phase.viscosity and made.cohesion is per_phase.cohesion
    assert made.phase_delta is per_phase.delta and made.phase is phase
    inviscid, _ = _coefficients("hydrostatic2", viscosity=0.0)
    assert SceneTerms(inviscid, table).of(phase=phase).viscosity is None
