"""How one time step advances the loop state, on the host (numba, the CPU) or on a GPU.

Both steppers do the same things in the same order: one RK4 step, the reflections of particles that grazed
through a wall, the stability monitor's checks (raising ``InstabilityError`` with the state before the step
kept as the last good one), the energy budget's work, and Chen et al.'s density re-initialisation when the
loop asks for it. The time loop (``runner.simulate``) only says when.

``HostSteps`` keeps ``loop.state`` current after every step, and re-sorts the particles by cell every
``reorder_every`` steps for memory locality. ``DeviceSteps`` keeps the state on the GPU between steps; the loop
calls ``sync`` before it reads ``loop.state`` (outputs, snapshots, checkpoints, the end of the run).
"""

from __future__ import annotations

import numpy as np

from sphbench.core.integrate import InstabilityError, rk4_step
from sphbench.core.neighbours import spatial_order
from sphbench.gpu.report import report_flags


def _forwarded(holder, name):
    """A property that reads and sets ``self.<holder>.<name>``: the right-hand side evaluations, which each
    backend counts where it evaluates them."""
    return property(lambda self: getattr(getattr(self, holder), name),
                    lambda self, count: setattr(getattr(self, holder), name, count))


class _BudgetedStep:
    """RK4 step that also integrates the energy budget's powers with the same weights (fourth order)."""

    def __init__(self, solver):
        self.solver = solver
        self._stages = []

    def derivatives(self, t, state):
        out = self.solver.derivatives(t, state)
        self._stages.append(self.solver.power)
        return out

    def step(self, t, state, dt):
        self._stages = []
        new = rk4_step(self.derivatives, t, state, dt)
        p1, p2, p3, p4 = self._stages
        self._pending = dt / 6.0 * (p1 + 2.0 * p2 + 2.0 * p3 + p4)
        return new

    def accept(self, work):
        """Add the accepted step's work to ``work`` (walls, viscosity, diffusion; J/m), in place."""
        work += self._pending


def compile_host_kernels(solver, monitor, state, dt):
    """One evaluation, one RK4 step and the monitor's checks on a throw-away copy, so that compiling every
    kernel (or loading it from numba's cache) is set-up time: on a cold cache it is tens of seconds, which
    would otherwise be counted in the loop's time and its steps per second.

    Everything is evaluated at t = 0, an instant the run asks for anyway (a moving wall's law is a function
    of t alone, so the trial leaves nothing of itself in the run)."""
    trial = rk4_step(lambda _t, s: solver.derivatives(0.0, s), 0.0, state, dt)
    if np.isfinite(trial).all():
        monitor.reflect(trial, 0.0, state, 0.0, solver.mass)
    try:
        monitor.check(trial, 1, 0.0, state, 0.0, solver.phase)
    except InstabilityError:
        pass   # reported by the loop's own check of the real step


class HostSteps:
    """Steps on the CPU: the state is a numpy array in ``loop.state`` at all times."""

    def __init__(self, solver, monitor, scene):
        self.solver = solver
        self.monitor = monitor
        self.scene = scene
        self.budget = _BudgetedStep(solver) if solver.features.energy_budget else None

    def compile(self, loop, dt):
        compile_host_kernels(self.solver, self.monitor, loop.state, dt)

    def advance(self, loop, t, h):
        solver, monitor = self.solver, self.monitor
        if loop.step % self.scene.scheme.reorder_every == 0:
            perm = spatial_order(loop.state[0], loop.state[1], self.scene.support)
            # state[:, perm] would be Fortran-ordered: strided rows, and every kernel compiled a second time
            loop.state = np.ascontiguousarray(loop.state[:, perm])
            loop.ids = loop.ids[perm]
            solver.reorder(perm)
        state = loop.state
        if self.budget is None:
            new_state = rk4_step(solver.derivatives, t, state, h)
        else:
            new_state = self.budget.step(t, state, h)
        if np.isfinite(new_state).all():
            count, energy = monitor.reflect(new_state, t + h, state, t, solver.mass)
            loop.reflections += count
            loop.reflection_energy += energy
        monitor.check(new_state, loop.step + 1, t + h, state, t, solver.phase)
        loop.state = new_state
        if self.budget is not None:
            self.budget.accept(loop.budget_work)

    def reinitialise_density(self, loop):
        loop.state[4] = self.solver.reinitialised_density(loop.t, loop.state)

    def sync(self, loop):
        """Nothing to copy: the host holds the state."""

    evaluations = _forwarded("solver", "rhs_evaluations")


class DeviceSteps:
    """Steps on the GPU (``sphbench.gpu.solver.CudaSolver``): the host reads one small report a step."""

    def __init__(self, solver, monitor, scene):
        from sphbench.gpu.solver import CudaSolver
        self.solver = solver
        self.monitor = monitor
        self.walls = bool(solver.walls.walls)
        self.gpu = CudaSolver(scene, solver)

    def compile(self, loop, dt):
        """A step from the loop's state (compiling every kernel), then that state loaded again."""
        self.gpu.load(loop.state)
        self.gpu.step(0.0, dt, self.walls, self.walls)
        self.gpu.load(loop.state)

    def advance(self, loop, t, h):
        """A problem the device flags is named by the CPU monitor on the copied state (the same words as a
        CPU run); the state before the step is then the loop's last good one."""
        report, power = self.gpu.step(t, h, reflect=self.walls, check_walls=self.walls)
        problem, count, energy = report_flags(report)
        if problem:
            previous = self.gpu.previous.copy_to_host()
            try:
                self.monitor.check(self.gpu.host_state(), loop.step + 1, t + h, previous, t, self.solver.phase)
            except InstabilityError:
                loop.state = previous
                raise
        loop.reflections += count
        loop.reflection_energy += energy
        if power is not None:
            p1, p2, p3, p4 = power
            loop.budget_work += h / 6.0 * (p1 + 2.0 * p2 + 2.0 * p3 + p4)

    def reinitialise_density(self, loop):
        self.gpu.reinitialise_density(loop.t)

    def sync(self, loop):
        loop.state = self.gpu.host_state()

    evaluations = _forwarded("gpu", "evaluations")
