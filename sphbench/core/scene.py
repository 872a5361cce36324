"""What a run simulates: particles, fluid, walls, gravity, numerical scheme, probes and time span.

A case builds a ``Scene``; the solver derives everything else (feature set, time step, ghosts) from it.
Every field is checked here, so bad input fails before anything is compiled, with a message that names the
parameter and its allowed range.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from sphbench.core.eos import EquationOfState
from sphbench.core.kernels import KERNELS, Kernel
from sphbench.core.phases import Phase
from sphbench.core.walls import Wall

DIFFUSIONS = ("none", "rusanov", "delta")
PRESSURE_GRADIENTS = ("symmetric", "plain")
INTERFACES = ("none", "cohesion", "chen")   # two-phase interface treatments (thesis 5.2)
CHEN_VISCOSITY = 0.02                        # the least artificial viscosity of Chen et al.'s variant


class SceneError(ValueError):
    """An invalid scene or scheme parameter."""


def require(condition: bool, message: str):
    if not condition:
        raise SceneError(message)


def _finite_positive(name, value):
    require(isinstance(value, (int, float)) and math.isfinite(value) and value > 0,
            f"{name} must be a finite number > 0, got {value!r}")


@dataclass(frozen=True)
class Scheme:
    """Numerical scheme: kernel, smoothing ratio, diffusion, viscosity, time step and stability limits."""

    kernel: str = "gaussian"
    kappa: float = 1.33           # eps = kappa dx
    diffusion: str = "rusanov"    # none | rusanov | delta
    delta: float = 0.1            # delta-SPH coefficient
    viscosity: float = 0.0        # artificial viscosity alpha (0 = off)
    cfl: float = 1.0              # CFL = dt c0 / eps (thesis eq. 3.1)
    dt: float | None = None       # a given time step overrides the CFL number
    density_band: tuple[float, float] = (0.7, 1.3)   # allowed rho/rho0 before a run is declared unstable
    max_mach: float = 0.5         # allowed |u| / c0
    reorder_every: int = 10       # steps between re-sorting the particles by cell
    wall_tolerance: float = 0.5   # depth behind a wall (in dx) up to which a particle is reflected, not fatal
    # Chen et al.'s two-phase variant (thesis 5.2.2): plain gradient -1/rho_i sum_j P_j grad W V_j (eq. 5.10),
    # density re-initialisation every N steps (eqs. 5.11-5.12; 0 = never), EOS evaluated at
    # max(rho, density_floor rho0) against negative pressures (0 = no floor)
    pressure_gradient: str = "symmetric"
    density_reinit_every: int = 0
    density_floor: float = 0.0

    def __post_init__(self):
        require(self.kernel in KERNELS, f"kernel must be one of {sorted(KERNELS)}, got {self.kernel!r}")
        require(self.diffusion in DIFFUSIONS, f"diffusion must be one of {list(DIFFUSIONS)}, got {self.diffusion!r}")
        require(math.isfinite(self.kappa) and 0.5 <= self.kappa <= 3.0,
                f"kappa must be in [0.5, 3] (eps = kappa dx), got {self.kappa!r}")
        require(math.isfinite(self.delta) and 0.0 <= self.delta <= 1.0, f"delta must be in [0, 1], got {self.delta!r}")
        require(math.isfinite(self.viscosity) and 0.0 <= self.viscosity <= 10.0,
                f"viscosity (alpha) must be in [0, 10], got {self.viscosity!r}")
        require(math.isfinite(self.cfl) and 0.0 < self.cfl <= 2.0, f"cfl must be in (0, 2], got {self.cfl!r}")
        if self.dt is not None:
            _finite_positive("dt", self.dt)
        lo, hi = self.density_band
        require(0.0 < lo < 1.0 < hi, f"density_band must satisfy 0 < low < 1 < high, got {self.density_band!r}")
        require(0.0 < self.max_mach <= 1.0, f"max_mach must be in (0, 1], got {self.max_mach!r}")
        require(math.isfinite(self.wall_tolerance) and 0.0 <= self.wall_tolerance <= 1.0,
                f"wall_tolerance must be in [0, 1] (units of dx), got {self.wall_tolerance!r}")
        require(isinstance(self.reorder_every, int) and self.reorder_every >= 1,
                f"reorder_every must be an integer >= 1, got {self.reorder_every!r}")
        require(self.pressure_gradient in PRESSURE_GRADIENTS,
                f"pressure_gradient must be one of {list(PRESSURE_GRADIENTS)}, got {self.pressure_gradient!r}")
        require(isinstance(self.density_reinit_every, int) and self.density_reinit_every >= 0,
                f"density_reinit_every must be an integer >= 0 (0 = never), got {self.density_reinit_every!r}")
        require(math.isfinite(self.density_floor) and 0.0 <= self.density_floor <= 1.0,
                f"density_floor must be in [0, 1] (a fraction of rho0; 0 = none), got {self.density_floor!r}")

    @classmethod
    def from_parameters(cls, params) -> "Scheme":
        """The scheme a case's resolved parameters choose: the one place where parameters become a scheme.

        ``interface`` (two-phase cases) = "chen" applies Chen et al.'s variant (thesis 5.2.2): no density
        diffusion, an artificial viscosity of at least CHEN_VISCOSITY, the plain pressure gradient, the
        densities re-initialised every ``reinit_every`` steps and the EOS floored at rho0."""
        chen = params.get("interface", "none") == "chen"
        return cls(kernel=params["kernel"], kappa=params["kappa"],
                   diffusion="none" if chen else params["diffusion"], delta=params["delta"],
                   viscosity=max(params["viscosity"], CHEN_VISCOSITY) if chen else params["viscosity"],
                   cfl=params["cfl"], dt=params["dt"] or None,
                   pressure_gradient="plain" if chen else "symmetric",
                   density_reinit_every=params["reinit_every"] if chen else 0,
                   density_floor=1.0 if chen else 0.0)

    @property
    def kernel_obj(self) -> Kernel:
        return Kernel(self.kernel)

    def describe(self) -> dict:
        return {
            "kernel": self.kernel, "kappa": self.kappa, "diffusion": self.diffusion, "delta": self.delta,
            "viscosity": self.viscosity, "cfl": self.cfl, "dt": self.dt, "density_band": list(self.density_band),
            "max_mach": self.max_mach, "reorder_every": self.reorder_every,
            "wall_tolerance": self.wall_tolerance, "pressure_gradient": self.pressure_gradient,
            "density_reinit_every": self.density_reinit_every, "density_floor": self.density_floor,
        }


@dataclass
class Particles:
    """Fluid particles as a structure of arrays (SI units). ``phase`` indexes the scene's fluids."""

    x: np.ndarray
    y: np.ndarray
    u: np.ndarray
    v: np.ndarray
    rho: np.ndarray
    mass: np.ndarray
    phase: np.ndarray | None = None

    def __post_init__(self):
        n = np.asarray(self.x).size
        for name in ("x", "y", "u", "v", "rho", "mass"):
            arr = np.ascontiguousarray(getattr(self, name), dtype=np.float64).ravel()
            require(arr.size == n, f"particles.{name} has {arr.size} entries, expected {n}")
            require(bool(np.all(np.isfinite(arr))), f"particles.{name} holds non-finite values")
            setattr(self, name, arr)
        require(n > 0, "particles: the scene has no fluid particle")
        require(bool(np.all(self.rho > 0)), "particles.rho must be > 0")
        require(bool(np.all(self.mass > 0)), "particles.mass must be > 0")
        if self.phase is not None:
            self.phase = np.ascontiguousarray(self.phase, dtype=np.int64).ravel()
            require(self.phase.size == n, "particles.phase has the wrong length")

    @property
    def count(self) -> int:
        return self.x.size

    @classmethod
    def lattice(cls, xs, ys, dx, rho, u=0.0, v=0.0):
        """Particles on a square lattice: centres at (xs, ys) grids, mass = rho dx^2 (rho may vary per particle)."""
        gx, gy = np.meshgrid(np.asarray(xs, float), np.asarray(ys, float), indexing="xy")
        x = gx.ravel()
        y = gy.ravel()
        rho_arr = rho(x, y) if callable(rho) else np.full(x.size, float(rho))
        ones = np.ones(x.size)
        return cls(x, y, u * ones, v * ones, rho_arr, rho_arr * dx * dx)


@dataclass
class Scene:
    """A complete, validated simulation set-up."""

    name: str
    particles: Particles
    eos: EquationOfState
    dx: float
    t_end: float
    domain: tuple[float, float, float, float]         # xmin, xmax, ymin, ymax: leaving it is an instability
    walls: list[Wall] = field(default_factory=list)
    gravity: tuple[float, float] = (0.0, -9.81)
    scheme: Scheme = field(default_factory=Scheme)
    probes: list = field(default_factory=list)
    output_interval: float | None = None               # probe sampling period (s); default t_end / 200
    snapshot_times: tuple[float, ...] = ()
    metadata: dict = field(default_factory=dict)       # case-specific description for the result file
    energy_budget: bool = False                        # record the work of walls, viscosity and diffusion
    phases: tuple = ()     # several fluids: Phase per index of particles.phase; phases[0].eos must be ``eos``

    def __post_init__(self):
        _finite_positive("dx", self.dx)
        _finite_positive("t_end", self.t_end)
        if self.output_interval is None:
            self.output_interval = self.t_end / 200.0
        _finite_positive("output_interval", self.output_interval)
        xmin, xmax, ymin, ymax = self.domain
        require(xmin < xmax and ymin < ymax, f"domain must be (xmin, xmax, ymin, ymax) with min < max, got {self.domain}")
        require(all(math.isfinite(g) for g in self.gravity), f"gravity must be finite, got {self.gravity}")
        p = self.particles
        outside = (p.x < xmin) | (p.x > xmax) | (p.y < ymin) | (p.y > ymax)
        require(not outside.any(), f"{int(outside.sum())} particles start outside the domain {self.domain}")
        for t in self.snapshot_times:
            require(0 <= t <= self.t_end, f"snapshot time {t} must lie in [0, t_end={self.t_end}]")
        require(len(self.walls) <= 64, f"a scene may have at most 64 walls, got {len(self.walls)}")
        names = [pr.name for pr in self.probes]
        require(len(names) == len(set(names)), f"probe names must be unique, got {names}")
        self.phases = tuple(self.phases)
        if self.phases:
            require(all(isinstance(ph, Phase) for ph in self.phases), "phases must be a sequence of Phase")
            require(self.phases[0].eos == self.eos, "phases[0].eos must be the scene's eos")
            require(p.phase is not None, "particles.phase is required in a scene with phases")
            lo, hi = int(p.phase.min()), int(p.phase.max())
            require(0 <= lo and hi < len(self.phases),
                    f"particles.phase must be in [0, {len(self.phases) - 1}] (one per phase), got [{lo}, {hi}]")
        cohesive = any(ph.cohesion > 0.0 for ph in self.phases)
        chen = self.scheme.pressure_gradient == "plain" or self.scheme.density_reinit_every > 0
        require(not (self.energy_budget and (cohesive or chen)),
                "energy_budget is only available with the symmetric pressure gradient, no density "
                "re-initialisation and no cohesion (their work is not in the budget)")

    @property
    def eps(self) -> float:
        return self.scheme.kappa * self.dx

    @property
    def support(self) -> float:
        return self.scheme.kernel_obj.support(self.eps)

    @property
    def has_gravity(self) -> bool:
        return any(g != 0.0 for g in self.gravity)

    @property
    def phase_list(self) -> tuple:
        """The scene's fluids: its phases, or the single fluid of ``eos``."""
        return self.phases or (Phase("fluid", self.eos),)

    @property
    def multiphase(self) -> bool:
        return len(self.phases) > 1

    @property
    def max_sound_speed(self) -> float:
        """The largest reference sound speed: the one that sets the time step (the air's in two-phase)."""
        return max(ph.eos.c0 for ph in self.phase_list)

    def time_step(self) -> float:
        """dt from the CFL number, CFL = dt c0 / eps with the largest c0, unless the scheme gives dt."""
        if self.scheme.dt is not None:
            return float(self.scheme.dt)
        return self.scheme.cfl * self.eps / self.max_sound_speed

    def describe(self) -> dict:
        return {
            "name": self.name, "dx": self.dx, "eps": self.eps, "t_end": self.t_end, "domain": list(self.domain),
            "gravity": list(self.gravity), "particles": self.particles.count,
            "eos": {"rho0": self.eos.rho0, "c0": self.eos.c0, "gamma": self.eos.gamma, "linear": self.eos.linear},
            "walls": [w.describe() for w in self.walls], "probes": [pr.describe() for pr in self.probes],
            "output_interval": self.output_interval, "metadata": self.metadata,
            "phases": [ph.describe() for ph in self.phases],
        }
