r"""Solitary waves on a flat bed: theories, piston paddle laws and run-up on a vertical wall.

This reference is independent of any SPH code. Dimensional units throughout (m, s); the bed
is at ``y = 0``, the still-water level at ``y = h``, the wave travels toward ``+x`` into water
at rest, its crest at ``x = x0 + c t``. ``eps = a/h``, ``F = c/sqrt(g h)``, and
``s = x - x0 - c t`` is the co-moving coordinate (crest at ``s = 0``).

The package holds one module per concern:

* :mod:`references.soliton.theory` -- the wave theories (:class:`SolitaryWave`) and their limits;
* :mod:`references.soliton.piston` -- Goring's piston wave-maker (:class:`GoringPiston`);
* :mod:`references.soliton.wall_runup` -- run-up on a vertical wall (series, shallow water, fully nonlinear);
* :mod:`references.soliton.exact` -- the fully nonlinear Euler solitary wave (two solvers);
* :mod:`references.soliton.collision` -- the head-on collision (conformal-mapping potential flow).

Their public names are importable from the package itself.

Accuracy of this reference
--------------------------
* first / rayleigh / grimshaw: closed forms, round-off only (~1e-16 relative). The error
  *of the theory* against the exact wave is measured by the tests: profile error / a is O(eps)
  (first: 0.0044 at eps = 0.02; rayleigh: 0.0022) and O(eps^3) (grimshaw: 1.5e-6 at 0.02);
  Grimshaw's F^2 is off by ~ -0.034 eps^4.
* exact: the two independent solvers agree on the Froude number to < 1e-13 for
  0.1 <= a/h <= 0.8 and on the profile to 1e-11 a; interior velocities and pressure to
  ~1e-13 sqrt(gh) (checked on the surface, by the depth-averaged mass flux, by Bernoulli's
  law and against Tanaka's independent crest-line and bed velocities); the quintic splines
  (built on a 4x spectrally refined grid) add ~1e-14 h between nodes.
* fully nonlinear run-up: spectrally converged, RK4 (observed 4th order) Richardson-
  extrapolated, ~1e-8 h with the defaults; mass/energy conserved to ~1e-8 (tests).
* piston laws: Newton residual at round-off; speed and acceleration closed form (checked
  against finite differences); the exact-wave paddle agrees with a DOP853 integration of
  ``dX/dt = U(X, t)`` (rtol 1e-12) to 1e-10 m (the ODE tolerance).

Not included (see the package's tests and report): Fenton's ninth-order wave (coefficients not
available to this project), Malek-Mohammadi & Testik's paddle law (formula not retrieved),
the phase shift and amplitude loss after reflection (formulas not retrieved), and a fully
nonlinear run-up beyond a/h = 0.4 (not resolved by the uniform conformal grid at 0.5).

Style: like LANL ExactPack solvers, each object declares its ``parameters`` (name -> one-line
meaning) and ``defaults``, validates them when built (``ValueError`` naming the parameter and
the allowed range) and returns named fields when called.
"""

from .piston import GoringPiston, PistonState
from .wall_runup import (runup, runup_byatt_smith, runup_fully_nonlinear, runup_linear, runup_shallow_water,
                         runup_su_mirie, wall_foot_pressure_fully_nonlinear)
from .theory import (AMPLITUDE_LIMITS, CELERITY_MODELS, HIGHEST_WAVE_AMPLITUDE, HIGHEST_WAVE_FROUDE,
                     MAX_FROUDE_DUTYKH_CLAMOND, MCCOWAN_BREAKING_INDEX, SOLVERS, THEORIES, THESIS_K_LAMBDA,
                     SolitaryWave, SolitaryWaveSolution, Velocity)

__all__ = [
    "SolitaryWave",
    "SolitaryWaveSolution",
    "Velocity",
    "GoringPiston",
    "PistonState",
    "runup_linear",
    "runup_byatt_smith",
    "runup_su_mirie",
    "runup_shallow_water",
    "runup_fully_nonlinear",
    "runup",
    "wall_foot_pressure_fully_nonlinear",
    "THEORIES",
    "CELERITY_MODELS",
    "SOLVERS",
    "AMPLITUDE_LIMITS",
    "MCCOWAN_BREAKING_INDEX",
    "HIGHEST_WAVE_AMPLITUDE",
    "HIGHEST_WAVE_FROUDE",
    "MAX_FROUDE_DUTYKH_CLAMOND",
    "THESIS_K_LAMBDA",
]
