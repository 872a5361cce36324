"""The scheme: built from a case's parameters or a sweep's variant string, and the coefficients it hands to
the kernels."""

import numpy as np
import pytest

from sphbench.cases import get_case
from sphbench.cases.twophase import air_water_phases
from sphbench.core.errors import SceneError
from sphbench.core.phases import eos_table
from sphbench.core.scheme import CHEN_VISCOSITY, Scheme


def test_variant_strings_become_case_parameters():
    assert Scheme.variant_overrides("delta+visc") == {"diffusion": "delta", "viscosity": 0.02}
    assert Scheme.variant_overrides("wendland+rusanov+visc=0.05+linear") == {
        "kernel": "wendland", "diffusion": "rusanov", "viscosity": 0.05, "linear_eos": True}
    assert Scheme.variant_overrides("chen") == {"interface": "chen"}
    for bad, needle in [("rusanov+xsph", "unknown token 'xsph'"), ("visc=abc", "cannot read the viscosity"),
                        ("+", "names no variant")]:
        with pytest.raises(SceneError, match=needle):
            Scheme.variant_overrides(bad)


def test_a_variant_label_reads_back_as_the_same_parameters():
    params = {"kernel": "wendland", "diffusion": "delta", "viscosity": 0.05, "linear_eos": True}
    assert Scheme.variant_label(params) == "wendland+delta+visc=0.05+linear"
    assert Scheme.variant_overrides(Scheme.variant_label(params)) == params
    assert Scheme.variant_label({"diffusion": "rusanov", "viscosity": 0.02}) == "rusanov+visc"
    assert Scheme.variant_label({"diffusion": "rusanov", "interface": "chen"}) == "chen"   # no diffusion


def test_case_parameters_become_the_scheme_chen_included():
    case = get_case("dambreak2")
    plain = Scheme.from_parameters(case.resolve({"viscosity": 0.01}))
    assert (plain.diffusion, plain.viscosity, plain.pressure_gradient) == ("rusanov", 0.01, "symmetric")
    assert not (plain.reinitialises_density or plain.floors_density)
    chen = Scheme.from_parameters(case.resolve({"interface": "chen", "viscosity": 0.01, "reinit_every": 7}))
    assert chen.diffusion == "none" and chen.viscosity == CHEN_VISCOSITY   # at least Chen et al.'s alpha
    assert chen.plain_gradient and chen.density_reinit_every == 7 and chen.density_floor == 1.0
    assert Scheme.from_parameters(case.resolve({"interface": "chen", "viscosity": 0.1})).viscosity == 0.1


def test_coefficients_are_the_thesis_ones_and_symmetric_between_phases():
    table = eos_table(air_water_phases(20.0, {"air_density": 1.29, "cohesion": 0.0, "interface": "none"}))
    eps = 0.013
    scheme = Scheme(diffusion="delta", delta=0.1, viscosity=0.05)
    one = scheme.coefficients(eps, table[:1], multiphase=False)
    rho_w, c_w = table[0, 0], table[0, 1]
    assert one.viscosity == pytest.approx(0.05 * eps * c_w * rho_w) and one.delta == pytest.approx(0.1 * c_w * eps)
    assert one.multiphase is None and one.plain_gradient is None
    phases = scheme.coefficients(eps, table, multiphase=True).multiphase
    cohesion, visc, delta = phases.cohesion, phases.viscosity, phases.delta
    assert np.array_equal(visc, visc.T)                      # momentum conserved across the interface
    assert np.allclose(np.diag(visc), 0.05 * eps * table[:, 1] * table[:, 0])   # alpha eps c0 rho0 in a phase
    # between phases: the mean sound speed and the harmonic mean density, below the water's own coefficient
    c_mean, rho_harmonic = table[:, 1].mean(), 2.0 / (1.0 / table[0, 0] + 1.0 / table[1, 0])
    assert visc[0, 1] == pytest.approx(0.05 * eps * c_mean * rho_harmonic) and visc[0, 1] < visc[0, 0]
    assert np.allclose(delta, 0.1 * eps * table[:, 1]) and np.all(cohesion == 0.0)
    bare = Scheme(diffusion="none").coefficients(eps, table[:1], multiphase=False)
    assert bare.viscosity is None and bare.delta is None and bare.density_floor == 0.0
