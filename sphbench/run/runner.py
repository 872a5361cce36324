"""Runs a scene from t = 0 to t_end: RK4 steps, stability monitor, probes, progress bar, timing.

``simulate`` always returns a ``RunResult``; when the run goes unstable the result holds the last good state,
``stable = False`` and the diagnosis, and every probe sample taken before the failure. Given a checkpoint
path it saves its progress at intervals and resumes from there after an interruption (``checkpoint``).
"""

from __future__ import annotations

import math
import sys
import time

from pathlib import Path

import numpy as np

from sphbench.run import checkpoint as checkpoints
from sphbench.cases.base import MetricDeclarationError
from sphbench.core.integrate import InstabilityError, StabilityMonitor, rk4_step
from sphbench.run.loop_state import LoopState
from sphbench.core.neighbours import spatial_order
from sphbench.core.phases import pressures
from sphbench.run.probes import BUDGET_COLUMNS, DIAGNOSTIC_COLUMNS, ProbeContext, diagnostics
from sphbench.run.result import RunResult, Series, machine_info
from sphbench.core.solver import Solver
from sphbench.run.user_probes import add_user_probes
from sphbench.gpu.backend import check_device, cuda_module, device_name
from sphbench.gpu.report import report_flags


class _Recorder:
    """Appends probe and diagnostic rows at output times to the loop state's tables."""

    def __init__(self, probes, budget, loop):
        self.probes = probes
        self.loop = loop
        self.columns = dict(DIAGNOSTIC_COLUMNS)
        if budget:
            self.columns["energy_budget"] = BUDGET_COLUMNS
        loop.probe_rows = loop.probe_rows or {p.name: [] for p in probes}
        loop.diagnostic_rows = loop.diagnostic_rows or {k: [] for k in self.columns}

    def record(self, ctx, work=None):
        self.loop.output_times.append(ctx.t)
        for p in self.probes:
            self.loop.probe_rows[p.name].append(np.asarray(p.evaluate(ctx), float))
        for key, row in diagnostics(ctx).items():
            self.loop.diagnostic_rows[key].append(row)
        if work is not None:
            self.loop.diagnostic_rows["energy_budget"].append(work.copy())

    def series(self):
        t = np.asarray(self.loop.output_times)
        rows = self.loop.probe_rows
        probes = {p.name: Series(p.name, t, np.vstack(rows[p.name]), p.columns, p.unit, p.description)
                  for p in self.probes}
        diags = {k: Series(k, t, np.vstack(rows), self.columns[k][0], self.columns[k][1])
                 for k, rows in self.loop.diagnostic_rows.items()}
        return probes, diags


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


class _Progress:
    """A tqdm bar over simulated time with steps/s, shown only on a terminal (or when forced)."""

    def __init__(self, t_end, enabled):
        self.bar = None
        if enabled is None:
            enabled = sys.stderr.isatty()
        if enabled:
            from tqdm import tqdm
            self.bar = tqdm(total=t_end, unit="s(sim)", unit_scale=False, dynamic_ncols=True, leave=True,
                            bar_format="{l_bar}{bar}| t={n:.4g}/{total:.4g} s [{elapsed}<{remaining}{postfix}]")
        self.t0 = time.perf_counter()
        self.last = 0.0

    def update(self, t, step):
        if self.bar is None:
            return
        now = time.perf_counter()
        if now - self.last < 0.2:
            return
        self.last = now
        self.bar.n = t
        self.bar.set_postfix_str(f"{step / max(now - self.t0, 1e-9):.1f} steps/s", refresh=True)

    def close(self, t):
        if self.bar is not None:
            self.bar.n = t
            self.bar.refresh()
            self.bar.close()


def _state_arrays(state, ids, phase=None):
    x, y, u, v, rho = state
    out = {"x": x.copy(), "y": y.copy(), "u": u.copy(), "v": v.copy(), "rho": rho.copy(), "id": ids.copy()}
    if phase is not None:
        out["phase"] = phase.copy()
    return out


def _snapshot_arrays(state, ids, solver):
    """The state with each particle's EOS pressure and mass: what a viewer (XDMF) shows."""
    out = _state_arrays(state, ids, solver.phase)
    out["p"] = pressures(state[4], solver.phase, solver.eos_table)
    out["mass"] = solver.mass.copy()
    return out


def _compile_step_kernels(solver, monitor, state, dt):
    """One evaluation, one RK4 step and the monitor's checks on a throw-away copy, so that compiling every
    kernel (or loading it from numba's cache) is set-up time: on a cold cache it is tens of seconds, which
    would otherwise be counted in the loop's time and its steps per second.

    Everything is evaluated at t = 0: a moving wall's law may keep a warm start between calls (Goring's
    piston does, for its Newton iteration), and a call at another time would change the run's last bits."""
    trial = rk4_step(lambda _t, s: solver.derivatives(0.0, s), 0.0, state, dt)
    if np.isfinite(trial).all():
        monitor.reflect(trial, 0.0, state, 0.0, solver.mass)
    try:
        monitor.check(trial, 1, 0.0, state, 0.0, solver.phase)
    except InstabilityError:
        pass   # reported by the loop's own check of the real step


def _device_step(gpu, monitor, loop, t, h, phase):
    """One step on the GPU: RK4, reflections and checks there; the host reads the step's report. A problem
    is named by the CPU monitor on the copied state (the same words as a CPU run), and the state before the
    step is kept as the last good one."""
    walls = bool(monitor.walls.walls)
    report, power = gpu.step(t, h, reflect=walls, check_walls=walls)
    problem, count, energy = report_flags(report)
    if problem:
        previous = gpu.previous.copy_to_host()
        try:
            monitor.check(gpu.host_state(), loop.step + 1, t + h, previous, t, phase)
        except InstabilityError:
            loop.state = previous
            raise
    loop.reflections += count
    loop.reflection_energy += energy
    if power is not None:
        p1, p2, p3, p4 = power
        loop.budget_work += h / 6.0 * (p1 + 2.0 * p2 + 2.0 * p3 + p4)


def simulate(scene, *, case="", parameters=None, progress=None, checkpoint=None,
             checkpoint_interval=None, device="cpu") -> RunResult:
    """Run ``scene`` to its t_end and return the result (not yet written to disk).

    ``device``: "cpu", or "cuda" for the state resident on a GPU (``sphbench.gpu``; DeviceUnavailable when
    there is none). The probes, snapshots and checkpoints are the same: at their times the state is copied
    back and the CPU solver's neighbourhood serves the probes.

    ``checkpoint``: a file path. The loop state (``LoopState``) is saved there every ``checkpoint_interval``
    simulated seconds (default t_end / 20), and a run that finds a checkpoint of the same scene there resumes
    from it, repeating exactly the steps the interrupted run would have taken. The caller removes the file
    once the result is safe (``run_scored`` does).
    """
    check_device(device)
    wall0 = time.perf_counter()
    solver = Solver(scene)
    if device == "cuda":
        cuda_module()   # no device: stop before any work
    monitor = StabilityMonitor(scene, solver.walls)
    p = scene.particles
    dt = scene.time_step()
    budget = _BudgetedStep(solver) if solver.features.energy_budget else None
    loop = LoopState(t=0.0, step=0, state=np.stack((p.x, p.y, p.u, p.v, p.rho)).astype(np.float64),
                     ids=np.arange(p.count), next_output=scene.output_interval,
                     pending_snapshots=sorted(scene.snapshot_times),
                     budget_work=None if budget is None else np.zeros(3))

    if device == "cpu":   # a GPU run compiles its own kernels below (the CPU's serve only its outputs)
        _compile_step_kernels(solver, monitor, loop.state, dt)
    saved = checkpoints.load(checkpoint, scene) if checkpoint else None
    resumed_at = None
    if saved is not None:
        loop = saved
        solver.reorder(loop.ids)   # masses and phases follow the particles' order (see LoopState)
        resumed_at = loop.t
    gpu = None
    if device == "cuda":   # after a resume's re-sort: the device takes the masses and phases in this order
        from sphbench.gpu.solver import CudaSolver
        gpu = CudaSolver(scene, solver)
        gpu.load(loop.state)
        gpu.step(0.0, dt, bool(solver.walls.walls), bool(solver.walls.walls))   # compiles, as on the CPU
        gpu.load(loop.state)
        gpu.evaluations = 0

    def sync():
        """The host's copy of the state, up to date (the device holds it between outputs)."""
        if gpu is not None:
            loop.state = gpu.host_state()
    recorder = _Recorder(scene.probes, budget is not None, loop)

    def output():
        nbh = solver.neighbourhood(loop.t, loop.state)
        work = None if budget is None else np.append(loop.budget_work, loop.reflection_energy)
        recorder.record(ProbeContext.of(loop.t, loop.state, nbh, solver), work)
        loop.ghosts_total += nbh.n_ghosts
        loop.outputs += 1

    def take_due_snapshots(until):
        while loop.pending_snapshots and loop.pending_snapshots[0] <= until:
            loop.take_snapshot(_snapshot_arrays(loop.state, loop.ids, solver))

    tiny = 1e-9 * dt
    if saved is None:
        output()
        take_due_snapshots(0.0)
    solver.rhs_evaluations = loop.rhs_evaluations
    setup_time = time.perf_counter() - wall0
    diagnosis = None
    reinit_every = scene.scheme.density_reinit_every
    interval = checkpoint_interval or scene.t_end / 20.0
    next_checkpoint = (math.floor(loop.t / interval + 1e-9) + 1) * interval
    bar = _Progress(scene.t_end, progress)
    loop0 = time.perf_counter()
    earlier_loop_time = loop.loop_time

    def save_checkpoint():
        sync()
        loop.rhs_evaluations = evaluations()
        loop.loop_time = earlier_loop_time + time.perf_counter() - loop0
        checkpoints.save(checkpoint, scene, loop)

    def evaluations():
        return solver.rhs_evaluations + (gpu.evaluations if gpu is not None else 0)

    try:
        monitor.check(loop.state, loop.step, loop.t, phase=solver.phase)  # a bad initial (or resumed) state too
        while loop.t < scene.t_end - tiny:
            t = loop.t
            if gpu is None and loop.step % scene.scheme.reorder_every == 0:
                perm = spatial_order(loop.state[0], loop.state[1], scene.support)
                # state[:, perm] would be Fortran-ordered: strided rows, and every kernel compiled a second time
                loop.state = np.ascontiguousarray(loop.state[:, perm])
                loop.ids = loop.ids[perm]
                solver.reorder(perm)
            state = loop.state
            h = min(dt, scene.t_end - t)
            if loop.pending_snapshots and loop.pending_snapshots[0] - t > tiny:
                h = min(h, loop.pending_snapshots[0] - t)  # land exactly on a requested snapshot time
            if gpu is not None:
                _device_step(gpu, monitor, loop, t, h, solver.phase)
            else:
                if budget is None:
                    new_state = rk4_step(solver.derivatives, t, state, h)
                else:
                    new_state = budget.step(t, state, h)
                if np.isfinite(new_state).all():
                    count, energy = monitor.reflect(new_state, t + h, state, t, solver.mass)
                    loop.reflections += count
                    loop.reflection_energy += energy
                monitor.check(new_state, loop.step + 1, t + h, state, t, solver.phase)
                loop.state = new_state
                if budget is not None:
                    budget.accept(loop.budget_work)
            loop.t = t + h
            loop.step += 1
            if reinit_every and loop.step % reinit_every == 0:
                if gpu is not None:
                    gpu.reinitialise_density(loop.t)
                else:
                    loop.state[4] = solver.reinitialised_density(loop.t, loop.state)
            due_snapshot = loop.pending_snapshots and loop.pending_snapshots[0] <= loop.t + tiny
            if loop.t >= loop.next_output - tiny or due_snapshot:
                sync()
            if loop.t >= loop.next_output - tiny:
                output()
                # the next multiple of the interval (a step longer than the interval skips the ones inside it)
                loop.next_output = (math.floor(loop.t / scene.output_interval + 1e-9) + 1) * scene.output_interval
            take_due_snapshots(loop.t + tiny)
            if checkpoint and loop.t >= next_checkpoint - tiny and loop.t < scene.t_end - tiny:
                save_checkpoint()
                next_checkpoint = (math.floor(loop.t / interval + 1e-9) + 1) * interval
            bar.update(loop.t, loop.step)
    except InstabilityError as err:
        diagnosis = err.renumbered(loop.ids).to_dict()
    finally:
        bar.close(loop.t)
    if gpu is not None and diagnosis is None:
        sync()
    loop_time = earlier_loop_time + time.perf_counter() - loop0

    probes, diags = recorder.series()
    final = _state_arrays(loop.state, loop.ids, solver.phase)
    final["mass"] = solver.mass.copy()
    return RunResult(
        case=case or scene.name,
        parameters=dict(parameters or {}),
        scene=scene.describe(),
        solver={**scene.scheme.describe(), "dt": dt, "device": device,
                "card": device_name() if gpu is not None else None,
                "cfl_effective": dt * scene.max_sound_speed / scene.eps,
                "features": solver.features.as_dict(), "wall_reflections": loop.reflections,
                "resumed_at": resumed_at},
        wall_time_s=earlier_loop_time + time.perf_counter() - wall0,   # a resumed run: all its pieces' loops
        setup_time_s=setup_time,
        loop_time_s=loop_time,
        particles=p.count,
        ghosts_mean=loop.ghosts_total / max(loop.outputs, 1),
        steps=loop.step,
        rhs_evaluations=evaluations(),
        t_reached=loop.t,
        stable=diagnosis is None,
        diagnosis=diagnosis,
        probes=probes,
        diagnostics=diags,
        snapshots=loop.snapshots,
        final_state=final,
        machine=machine_info(),
    )


def run_scored(case, params, path, progress=None, user_probes=(), device="cpu") -> tuple[RunResult, str]:
    """Build the case's scene, simulate it, score a stable run and write the result file (atomically).

    ``user_probes``: probe texts (``sphbench.run.user_probes``) added to the scene: recorded, not scored.

    Returns the result and why it could not be scored ("" when scored, or unstable): a run whose scoring
    fails (e.g. its data set is missing) is still written, to be scored later with ``sphbench score``.
    """
    checkpoint = Path(path).with_name(Path(path).name + ".checkpoint")
    scene = case.build(params)
    add_user_probes(scene, user_probes)
    result = simulate(scene, case=case.name, parameters=params, progress=progress, checkpoint=checkpoint,
                      device=device)
    scoring_error = ""
    if result.stable:
        try:
            result.metrics = [m.to_dict() for m in case.evaluate(result)]
        except MetricDeclarationError:   # a bug in the case, not in the run: say so loudly
            result.write(path)
            raise
        except Exception as err:   # a missing data set must not lose the run
            scoring_error = str(err)
    result.write(path)
    checkpoint.unlink(missing_ok=True)   # the result is on disk: nothing left to resume
    return result, scoring_error
