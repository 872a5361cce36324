r"""Run-up of a solitary wave on a vertical wall (package docstring: conventions and accuracy).

Run-up on a vertical wall
-------------------------
``runup_fully_nonlinear`` (head-on collision of two exact waves, conformal-mapping
potential-flow solver, :mod:`references.soliton.collision`, 0 < a/h <= 0.4),
``runup_linear`` (2a), ``runup_byatt_smith`` (second order, Byatt-Smith 1971:
``R/h = 2 eps + eps^2/2``), ``runup_su_mirie`` (third order, Su & Mirie 1980, JFM 98, 509:
``R/h = 2 eps + eps^2/2 + 3 eps^3/4``), ``runup_shallow_water`` (hydrostatic, Riemann
invariant: ``sqrt(1 + R/h) = 2 sqrt(1 + eps) - 1``). The two classical series are quoted
from the literature as collected in the project notes (not re-derived); their common
``eps^2`` coefficient is confirmed by the shallow-water result (derived in its docstring).
Breaking limits: :data:`MCCOWAN_BREAKING_INDEX` (0.78, empirical/quoted),
:data:`HIGHEST_WAVE_AMPLITUDE` (0.8332, cited).

"""

from __future__ import annotations


import numpy as np

from .._validate import choice as _choice
from .._validate import real as _real

from .theory import HIGHEST_WAVE_AMPLITUDE, _out


def _runup_args(a, h):
    a = np.asarray(a, dtype=float)
    h = _real("h", h, "m", gt=0.0)
    if a.size and (np.any(~np.isfinite(a)) or np.any(a <= 0.0)
                   or np.any(a / h > HIGHEST_WAVE_AMPLITUDE)):
        raise ValueError(f"a/h must be in (0, {HIGHEST_WAVE_AMPLITUDE}] (highest solitary wave), "
                         f"got a/h in [{np.min(a) / h:g}, {np.max(a) / h:g}]")
    return a, h


def runup_linear(a, h: float = 1.0):
    """Linear maximum run-up on a vertical wall, ``R = 2 a`` (m); reflection doubles the wave."""
    a, h = _runup_args(a, h)
    return _out(2.0 * a, a)


def runup_byatt_smith(a, h: float):
    """Second-order maximum run-up (Byatt-Smith 1971, JFM 49, 625): ``R/h = 2 eps + eps^2/2``.

    Quoted from the literature (project notes section 7.1); the eps^2 coefficient is confirmed
    independently by :func:`runup_shallow_water` (dispersion enters only at eps^3).
    """
    a, h = _runup_args(a, h)
    e = a / h
    return _out(h * (2.0 * e + 0.5 * e**2), a)


def runup_su_mirie(a, h: float):
    """Third-order maximum run-up (Su & Mirie 1980, JFM 98, 509).

    ``R/h = 2 eps + eps^2/2 + 3 eps^3/4``.

    Head-on collision of two equal solitary waves, equivalent to reflection at a wall. Quoted
    as in the project notes (section 7.1); not re-derived here.
    """
    a, h = _runup_args(a, h)
    e = a / h
    return _out(h * (2.0 * e + 0.5 * e**2 + 0.75 * e**3), a)


def runup_shallow_water(a, h: float):
    """Hydrostatic (nonlinear shallow-water, non-dispersive) run-up of a long simple wave.

    In the right-going incident simple wave the invariant ``u - 2 sqrt(g(h+eta))`` equals its
    still-water value ``-2 sqrt(g h)``, so the crest carries ``u_a = 2 sqrt(g(h+a)) - 2 sqrt(g h)``.
    The invariant ``u + 2 sqrt(g(h+eta))`` is carried unchanged from the crest to the wall, where
    ``u = 0``: ``2 sqrt(g(h+R)) = u_a + 2 sqrt(g(h+a))``, i.e.
    ``sqrt(1 + R/h) = 2 sqrt(1 + eps) - 1`` and ``R/h = 2 eps + eps^2/2 - eps^3/4 + ...`` (derived for this project; valid before the
    wave steepens into a bore). Without dispersion it checks only the eps^2 term of the
    classical series.
    """
    a, h = _runup_args(a, h)
    e = a / h
    return _out(h * ((2.0 * np.sqrt(1.0 + e) - 1.0) ** 2 - 1.0), a)


def runup_fully_nonlinear(a: float, h: float, n: int | None = None, dt: float | None = None):
    """Fully nonlinear (potential-flow) maximum run-up (m) on a vertical wall, 0 < a/h <= 0.4.

    Head-on collision of two exact solitary waves computed by a periodic time-dependent
    conformal-mapping solver (:mod:`references.soliton.collision`; about 1e-8 h accurate with
    the defaults, a few seconds per amplitude, cached). ``n``/``dt``: grid points / time step.
    """
    from references.soliton.collision import head_on_collision

    h = _real("h", h, "m", gt=0.0)
    a = _real("a", a, "m", gt=0.0)
    return h * head_on_collision(round(a / h, 15), n=n, dt=dt).runup


def wall_foot_pressure_fully_nonlinear(a: float, h: float, rho: float = 1000.0, g: float = 9.81,
                                      n: int | None = None, dt: float | None = None) -> float:
    """Fully nonlinear maximum gauge pressure (Pa) at the foot of a vertical wall, 0 < a/h <= 0.4.

    From the same head-on collision as :func:`runup_fully_nonlinear`: at the foot the velocity vanishes, so
    ``p = rho (g h - d phi_bed / dt)`` (:meth:`references.soliton.collision._Flow.foot_pressure`),
    Richardson-extrapolated over two time steps. Derived for this project (no published value quoted).
    """
    from references.soliton.collision import head_on_collision

    h = _real("h", h, "m", gt=0.0)
    a = _real("a", a, "m", gt=0.0)
    return rho * g * h * head_on_collision(round(a / h, 15), n=n, dt=dt).foot_pressure_max


_RUNUP = {
    "linear": lambda a, h: runup_linear(a, h),
    "byatt_smith": runup_byatt_smith,
    "su_mirie": runup_su_mirie,
    "shallow_water": runup_shallow_water,
    "fully_nonlinear": runup_fully_nonlinear,
}


def runup(a, h: float, theory: str = "su_mirie"):
    """Maximum run-up (m) on a vertical wall by ``theory`` in ('linear', 'byatt_smith',
    'su_mirie', 'shallow_water', 'fully_nonlinear'; the last for a scalar ``a`` only)."""
    theory = _choice("theory", theory, tuple(_RUNUP))
    return _RUNUP[theory](a, h)

