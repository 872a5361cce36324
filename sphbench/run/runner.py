"""Runs a scene from t = 0 to t_end: RK4 steps, stability monitor, probes, progress bar, timing.

``simulate`` always returns a ``RunResult``; when the run goes unstable the result holds the last good state,
``stable = False`` and the diagnosis, and every probe sample taken before the failure. Given a checkpoint
path it saves its progress at intervals and resumes from there after an interruption (``checkpoint``).
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np

from sphbench.run import checkpoint as checkpoints
from sphbench.core.integrate import InstabilityError, StabilityMonitor
from sphbench.run.loop_state import LoopState
from sphbench.core.phases import pressures
from sphbench.run.probes import BUDGET_COLUMNS, DIAGNOSTIC_COLUMNS, ProbeContext, diagnostics
from sphbench.run.result import RunResult, Series, machine_info
from sphbench.core.solver import Solver
from sphbench.run.compile_notice import announce_compilation
from sphbench.run.interrupt import Interrupted, StopRequests
from sphbench.gpu.backend import check_device, cuda_module, device_name
from sphbench.run.progress import Progress
from sphbench.run.steppers import DeviceSteps, HostSteps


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
        times = self.loop.output_times
        for p in self.probes:
            row, rows = np.asarray(p.evaluate(ctx), float), self.loop.probe_rows[p.name]
            self.loop.probe_rows[p.name].append(p.follow(times[-1], rows[-1], ctx.t, row) if rows else row)
        times.append(ctx.t)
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

    SIGINT or SIGTERM (``sphbench.run.interrupt``) ends the step in flight, saves the checkpoint and raises
    ``Interrupted``, which says where the checkpoint is.
    """
    with StopRequests() as stop:
        return _simulate(scene, case, parameters, progress, checkpoint, checkpoint_interval, device, stop)


def _simulate(scene, case, parameters, progress, checkpoint, checkpoint_interval, device, stop) -> RunResult:
    check_device(device)
    wall0 = time.perf_counter()
    solver = Solver(scene)
    if device == "cuda":
        cuda_module()   # no device: stop before any work
    if progress is not False:
        announce_compilation()   # a cold numba cache compiles for minutes before the bar shows: say so
    monitor = StabilityMonitor(scene, solver.walls)
    dt = scene.time_step()
    budget = solver.features.energy_budget
    loop, saved = _starting_loop(scene, solver, checkpoint, budget)
    resumed_at = loop.t if saved is not None else None
    # after a resume's re-sort: a device takes the masses and phases in this order
    steps = (DeviceSteps if device == "cuda" else HostSteps)(solver, monitor, scene)
    # compile_time_s: numba compiles a kernel (or loads it from its cache) on its first call, which is in this
    # warm-up (one throw-away evaluation and step, steppers.compile_host_kernels) for the solver's kernels and
    # in the first output below for the probes' and diagnostics'; both are timed, out of set-up and loop
    # (compiled, the first output takes milliseconds)
    compile0 = time.perf_counter()
    steps.compile(loop, dt)
    compile_time = time.perf_counter() - compile0
    recorder = _Recorder(scene.probes, budget, loop)

    def output():
        nbh = solver.neighbourhood(loop.t, loop.state, keep=device == "cpu")   # the next step starts from it
        work = np.append(loop.budget_work, loop.reflection_energy) if budget else None
        recorder.record(ProbeContext.of(loop.t, loop.state, nbh, solver), work)
        loop.ghosts_total += nbh.n_ghosts
        loop.outputs += 1

    def take_due_snapshots(until):
        while loop.pending_snapshots and loop.pending_snapshots[0] <= until:
            loop.take_snapshot(_snapshot_arrays(loop.state, loop.ids, solver))

    tiny = 1e-9 * dt
    if saved is None:
        output0 = time.perf_counter()
        output()
        compile_time += time.perf_counter() - output0
        take_due_snapshots(0.0)
    steps.evaluations = loop.rhs_evaluations
    setup_time = time.perf_counter() - wall0 - compile_time
    diagnosis = None
    reinit_every = scene.scheme.density_reinit_every
    interval = checkpoint_interval or scene.t_end / 20.0
    next_checkpoint = (math.floor(loop.t / interval + 1e-9) + 1) * interval
    bar = Progress(scene.t_end, progress, case or scene.name)
    loop0 = time.perf_counter()
    earlier_loop_time = loop.loop_time

    def save_checkpoint():
        steps.sync(loop)
        loop.rhs_evaluations = steps.evaluations
        loop.loop_time = earlier_loop_time + time.perf_counter() - loop0
        checkpoints.save(checkpoint, scene, loop)

    def stop_here(signum):
        """A signal arrived: the last step is complete; keep it in the checkpoint and say where."""
        if checkpoint:
            save_checkpoint()
        raise Interrupted(signum, loop.t, loop.step, checkpoint)

    try:
        monitor.check(loop.state, loop.step, loop.t, phase=solver.phase)  # a bad initial (or resumed) state too
        while loop.t < scene.t_end - tiny:
            if stop.requested:
                stop_here(stop.requested)
            t = loop.t
            h = min(dt, scene.t_end - t)
            if loop.pending_snapshots and loop.pending_snapshots[0] - t > tiny:
                h = min(h, loop.pending_snapshots[0] - t)  # land exactly on a requested snapshot time
            steps.advance(loop, t, h)
            loop.t = t + h
            loop.step += 1
            if reinit_every and loop.step % reinit_every == 0:
                steps.reinitialise_density(loop)
            due_snapshot = loop.pending_snapshots and loop.pending_snapshots[0] <= loop.t + tiny
            if loop.t >= loop.next_output - tiny or due_snapshot:
                steps.sync(loop)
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
    if stop.requested and diagnosis is None:   # it came during the last step: keep it, still say so
        stop_here(stop.requested)
    if diagnosis is None:
        steps.sync(loop)
    loop_time = earlier_loop_time + time.perf_counter() - loop0

    timing = {"wall_time_s": earlier_loop_time + time.perf_counter() - wall0,   # a resumed run: all its loops
              "setup_time_s": setup_time, "compile_time_s": compile_time, "loop_time_s": loop_time}
    return _run_result(scene, solver, loop, recorder, steps.evaluations, dt, device, resumed_at, timing,
                       diagnosis, case=case or scene.name, parameters=dict(parameters or {}))


def _starting_loop(scene, solver, checkpoint, budget) -> tuple[LoopState, LoopState | None]:
    """The loop's state at t = 0, or the checkpoint's where one of this scene can be resumed (the solver's
    masses and phases re-sorted to its particles' order); and the checkpoint's state, None if none."""
    p = scene.particles
    loop = LoopState(t=0.0, step=0, state=np.stack((p.x, p.y, p.u, p.v, p.rho)).astype(np.float64),
                     ids=np.arange(p.count), next_output=scene.output_interval,
                     pending_snapshots=sorted(scene.snapshot_times),
                     budget_work=np.zeros(3) if budget else None)
    saved = checkpoints.load(checkpoint, scene) if checkpoint else None
    if saved is None:
        return loop, None
    solver.reorder(saved.ids)   # masses and phases follow the particles' order (see LoopState)
    print(f"sphbench: resuming from checkpoint {checkpoint} at t = {saved.t:.6g} s of {scene.t_end:g} s "
          f"(step {saved.step})", file=sys.stderr)
    return saved, saved


def _run_result(scene, solver, loop, recorder, evaluations, dt, device, resumed_at, timing, diagnosis, *, case,
                parameters) -> RunResult:
    """The finished (or failed) run as a result: its series, final state, solver record and timing."""
    probes, diags = recorder.series()
    final = _state_arrays(loop.state, loop.ids, solver.phase)
    final["mass"] = solver.mass.copy()
    return RunResult(
        case=case, parameters=parameters, scene=scene.describe(),
        solver={**scene.scheme.describe(), "dt": dt, "device": device,
                "card": device_name() if device == "cuda" else None,
                "cfl_effective": dt * scene.max_sound_speed / scene.eps,
                "features": solver.features.as_dict(), "wall_reflections": loop.reflections,
                "resumed_at": resumed_at},
        **timing, particles=scene.particles.count, ghosts_mean=loop.ghosts_total / max(loop.outputs, 1),
        steps=loop.step, rhs_evaluations=evaluations, t_reached=loop.t, stable=diagnosis is None,
        diagnosis=diagnosis, probes=probes, diagnostics=diags, snapshots=loop.snapshots, final_state=final,
        machine=machine_info())
