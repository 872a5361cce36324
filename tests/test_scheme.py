"""The scheme: built from a case's parameters or a sweep's variant string, and the coefficients it hands to
the kernels."""

import dataclasses
import json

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


# a valid value for each field other than its default (a field added to Scheme must be added here)
OTHER_VALUES = {"kernel": "wendland", "kappa": 1.5, "diffusion": "delta", "delta": 0.2, "viscosity": 0.05,
                "cfl": 0.5, "dt": 1e-4, "density_band": (0.8, 1.2), "max_mach": 0.3, "reorder_every": 5,
                "wall_tolerance": 0.25, "pressure_gradient": "plain", "density_reinit_every": 20,
                "density_floor": 1.0}


def test_every_scheme_field_changes_its_description():
    """The description is the checkpoint's fingerprint of the scheme: a field it left out would let a run
    resume under another scheme."""
    assert sorted(OTHER_VALUES) == sorted(f.name for f in dataclasses.fields(Scheme))
    base = Scheme().describe()
    json.dumps(base)   # it is written into checkpoints and results
    for name, value in OTHER_VALUES.items():
        changed = Scheme(**{name: value}).describe()
        assert changed != base, name
        assert [k for k in base if base[k] != changed[k]] == [name]


def test_the_description_keeps_the_fingerprints_of_existing_checkpoints():
    """Its keys and their order are the hand-written description's, whose JSON every checkpoint carries."""
    assert json.dumps(Scheme().describe()) == (
        '{"kernel": "gaussian", "kappa": 1.33, "diffusion": "rusanov", "delta": 0.1, "viscosity": 0.0, '
        '"cfl": 1.0, "dt": null, "density_band": [0.7, 1.3], "max_mach": 0.5, "reorder_every": 10, '
        '"wall_tolerance": 0.5, "pressure_gradient": "symmetric", "density_reinit_every": 0, "density_floor": 0.0}')
