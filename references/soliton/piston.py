r"""Piston wave-makers for a solitary wave (package docstring: conventions and accuracy).

Piston wave-makers (:class:`GoringPiston`)
------------------------------------------
Goring (1978): the paddle moves with the depth-averaged velocity of the target wave at the
paddle, ``dX/dt = c eta/(h + eta)``, the target crest being at ``x = c t - lambda`` (the
paddle at rest at ``X = 0`` for ``t <= 0``). With ``s = X - (c t - lambda)`` the ODE gives
``dX/ds = -eta(s)/h`` for *any* symmetric permanent-form profile, so exactly

    X = (Q(lambda) - Q(s)) / h,     c t = X - s + lambda,     Q(s) = int_0^s eta ds'.

For ``eta = a sech^2(k s)`` this is Goring's implicit law
``X = a/(k h) [tanh(k (c t - X - lambda)) + tanh(k lambda)]``; for the Grimshaw and exact
waves the same quadrature is evaluated with their own ``Q`` (closed form / spectral), which
is the "Goring method applied to the exact wave". ``s(t)`` is found by a safeguarded,
vectorised Newton iteration (``dG/ds <= -1``) to round-off; the speed is
``c eta/(h + eta)`` and the acceleration ``-c^2 h^2 eta'(s)/(h + eta)^3`` in closed form.
Stroke ``S = 2 Q(inf)/h`` (``= 2 a/(k h)`` for sech^2), duration ``T = (2 lambda + S)/c``
(``= 2 (k lambda + a/h)/(k c)`` for sech^2, Goring's convention); the paddle is at the
symmetric phase ``s = -lambda``, displaced by ``2 Q(lambda)/h = S tanh(k lambda)``, at
``(2 lambda + 2 Q(lambda)/h)/c``. Start shift: ``k lambda = 3.8`` (thesis, default)
or ``eta(lambda) = start_ratio * a`` (``start_ratio = 0.001`` is the thesis's stated intent;
``k lambda = 3.8`` is ``start_ratio = 0.002``).

"""

from __future__ import annotations

from typing import ClassVar, NamedTuple

import numpy as np
from scipy.optimize import brentq

from .._repr import call_repr
from .._validate import real as _real

from .theory import THESIS_K_LAMBDA, SolitaryWave


class PistonState(NamedTuple):
    """Paddle position (m), speed (m/s) and acceleration (m/s^2)."""

    position: np.ndarray
    speed: np.ndarray
    accel: np.ndarray


class GoringPiston:
    """Goring's piston law for a target :class:`SolitaryWave` (any theory).

    Position, speed and acceleration are exact closed forms of the implicit solution of
    ``dX/dt = c eta(X, t)/(h + eta(X, t))`` (module docstring); ``position``, ``speed`` and
    ``accel`` accept a scalar ``t`` (fast path, ~10 us for the closed-form theories) or an array
    (vectorised). Either is a Newton iteration from the middle of the paddle's bracket, a function
    of ``t`` alone: a warm start from the previous call would make the last bits depend on which
    instants were asked before (a run resumed from a checkpoint would then leave the uninterrupted
    run's trajectory). The paddle is at rest at ``x_start`` for ``t <= t_start``.
    """

    parameters: ClassVar[dict[str, str]] = {
        "wave": "target SolitaryWave (its x0 is ignored: the paddle sets the phase)",
        "k_lambda": "start shift k*lambda (-), > 0, with k = wave.k; default 3.8 (thesis)",
        "start_ratio": "alternative start shift: eta(lambda)/a at the paddle at t_start, in (0, 1)",
        "t_start": "time at which the paddle starts moving (s)",
        "x_start": "rest position of the paddle (m)",
    }
    defaults: ClassVar[dict[str, object]] = {
        "k_lambda": None, "start_ratio": None, "t_start": 0.0, "x_start": 0.0,
    }

    def __init__(self, wave: SolitaryWave, k_lambda: float | None = None,
                 start_ratio: float | None = None, t_start: float = 0.0,
                 x_start: float = 0.0) -> None:
        if not isinstance(wave, SolitaryWave):
            raise ValueError(f"wave must be a SolitaryWave, got {type(wave).__name__}")
        self.wave = wave
        if k_lambda is not None and start_ratio is not None:
            raise ValueError("give at most one of k_lambda and start_ratio, got both")
        if start_ratio is not None:
            self.start_ratio = _real("start_ratio", start_ratio, "-", gt=0.0, lt=1.0)
            target = self.start_ratio * wave.a
            # eta decreases monotonically from the crest: bracket and solve eta(lambda) = target
            hi = 1.0 / wave.k
            while wave._scalar_profile(hi)[0] > target:
                hi *= 2.0
                if hi > 1e6 * wave.h:
                    raise ValueError(f"start_ratio {start_ratio} is too small for this wave")
            self.shift = brentq(lambda s: wave._scalar_profile(s)[0] - target, 0.0, hi,
                                xtol=1e-15 * hi, rtol=1e-15)
            self.k_lambda = wave.k * self.shift
        else:
            self.k_lambda = _real("k_lambda", THESIS_K_LAMBDA if k_lambda is None else k_lambda,
                                  "-", gt=0.0)
            self.shift = self.k_lambda / wave.k
            self.start_ratio = wave._scalar_profile(self.shift)[0] / wave.a
        self.t_start = _real("t_start", t_start, "s")
        self.x_start = _real("x_start", x_start, "m")
        self._c = wave.celerity
        self._h = wave.h
        self._Q_lambda = wave._scalar_profile(self.shift)[2]
        self._Q_inf = 0.5 * wave.mass
        self._cache_t = None
        self._cache = None

    def __repr__(self) -> str:
        return call_repr(self, wave=self.wave, k_lambda=self.k_lambda, t_start=self.t_start, x_start=self.x_start)

    # --- characteristic numbers -------------------------------------------------------
    @property
    def stroke(self) -> float:
        """Total stroke ``2 Q(inf)/h`` (m): ``2 a/(k h)`` for a sech^2 wave."""
        return 2.0 * self._Q_inf / self._h

    @property
    def final_position(self) -> float:
        """Asymptotic paddle position as t -> inf (m): ``x_start + (Q(lambda) + Q(inf))/h``."""
        return self.x_start + (self._Q_lambda + self._Q_inf) / self._h

    @property
    def duration(self) -> float:
        """Goring's generation time (s): ``(2 lambda + S)/c``, i.e. ``2 (k lambda + a/h)/(k c)``
        for sech^2 (the thesis's and OpenFOAM wave-makers' convention; it approximates the
        time of the symmetric phase, :attr:`symmetric_time`, by replacing ``S tanh(k lambda)``
        with ``S``)."""
        return (2.0 * self.shift + self.stroke) / self._c

    @property
    def symmetric_time(self) -> float:
        """Time (s) after start at which the paddle is at ``s = -lambda`` (the target wave's
        elevation there is again ``start_ratio * a``): ``(2 lambda + 2 Q(lambda)/h)/c``."""
        return (2.0 * self.shift + 2.0 * self._Q_lambda / self._h) / self._c

    @property
    def displacement_at_symmetric_time(self) -> float:
        """Paddle displacement at ``t_start + symmetric_time`` (m): ``2 Q(lambda)/h``
        (``S tanh(k lambda)`` for sech^2)."""
        return 2.0 * self._Q_lambda / self._h

    def target_wave(self) -> SolitaryWave:
        """The wave this paddle ideally generates: crest at ``x_start - lambda + c (t - t_start)``.
        """
        w = self.wave
        kw = {"celerity_model": w.celerity_model} if w.theory in ("first", "rayleigh") else {}
        if w.theory == "exact":
            kw["solver"] = w.solver
        return SolitaryWave(w.a, w.h, w.g, w.theory,
                            x0=self.x_start - self.shift - self._c * self.t_start, **kw)

    # --- Newton solve for s(t) ------------------------------------------------------
    def _solve_scalar(self, tau: float) -> float:
        c, h, lam, Ql = self._c, self._h, self.shift, self._Q_lambda
        lo = lam - c * tau
        hi = lo + self.stroke
        s = lo + 0.5 * self.stroke   # not the last call's root: the result must not depend on the calls before
        prof = self.wave._scalar_profile
        for _ in range(60):
            eta, _, Q = prof(s)
            G = (Ql - Q) / h - s + lam - c * tau
            if G > 0.0:
                lo = s
            else:
                hi = s
            step = G / (1.0 + eta / h)  # -G/G'
            s_new = s + step
            if not lo <= s_new <= hi:
                s_new = 0.5 * (lo + hi)
            # quadratic convergence: once the step is below 1e-9 (relative), the error of
            # the updated iterate is ~ step^2 * |G''/G'| ~ 1e-18, i.e. round-off
            converged = abs(s_new - s) <= 1e-9 * (abs(s) + h)
            s = s_new
            if converged:
                break
        return s

    def _solve_array(self, tau: np.ndarray) -> np.ndarray:
        c, h, lam, Ql = self._c, self._h, self.shift, self._Q_lambda
        w = self.wave
        lo = lam - c * tau
        hi = lo + self.stroke
        s = lo + 0.5 * self.stroke
        for _ in range(80):
            eta = np.asarray(w.profile(s))
            Q = np.asarray(w.volume(s))
            G = (Ql - Q) / h - s + lam - c * tau
            lo = np.where(G > 0.0, s, lo)
            hi = np.where(G > 0.0, hi, s)
            s_new = s + G / (1.0 + eta / h)
            bad = (s_new < lo) | (s_new > hi)
            s_new = np.where(bad, 0.5 * (lo + hi), s_new)
            done = np.all(np.abs(s_new - s) <= 1e-9 * (np.abs(s) + h))
            s = s_new
            if done:
                break
        return s

    def paddle_phase(self, t):
        """Co-moving abscissa ``s = X - (c (t - t_start) - lambda)`` of the paddle relative to
        the target crest (m); ``lambda`` at rest."""
        t = np.asarray(t, dtype=float)
        tau = t - self.t_start
        if t.ndim == 0:
            tt = float(tau)
            return self.shift if tt <= 0.0 else self._solve_scalar(tt)
        s = np.full(tau.shape, self.shift)
        m = tau > 0.0
        if np.any(m):
            s[m] = self._solve_array(tau[m])
        return s

    def state(self, t) -> PistonState:
        """Position (m), speed (m/s) and acceleration (m/s^2) at time(s) ``t`` (s)."""
        t_arr = np.asarray(t, dtype=float)
        c, h = self._c, self._h
        if t_arr.ndim == 0:
            tf = float(t_arr)
            if self._cache_t == tf:
                return self._cache
            if tf <= self.t_start:
                st = PistonState(self.x_start, 0.0, 0.0)
            else:
                s = self._solve_scalar(tf - self.t_start)
                eta, slope, Q = self.wave._scalar_profile(s)
                he = h + eta
                st = PistonState(self.x_start + (self._Q_lambda - Q) / h, c * eta / he,
                                 -c * c * h * h * slope / he**3)
            self._cache_t, self._cache = tf, st
            return st
        s = self.paddle_phase(t_arr)
        eta = np.asarray(self.wave.profile(s))
        slope = np.asarray(self.wave.profile_slope(s))
        Q = np.asarray(self.wave.volume(s))
        he = h + eta
        moving = t_arr > self.t_start
        X = np.where(moving, self.x_start + (self._Q_lambda - Q) / h, self.x_start)
        V = np.where(moving, c * eta / he, 0.0)
        A = np.where(moving, -c * c * h * h * slope / he**3, 0.0)
        return PistonState(X, V, A)

    def position(self, t):
        """Paddle position ``x_b(t)`` (m)."""
        return self.state(t).position

    def speed(self, t):
        """Paddle velocity ``dx_b/dt`` (m/s)."""
        return self.state(t).speed

    def accel(self, t):
        """Paddle acceleration ``d^2 x_b/dt^2`` (m/s^2)."""
        return self.state(t).accel

    __call__ = state


