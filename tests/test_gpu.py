"""The CUDA backend (sphbench.gpu) without a GPU: on numba's CUDA simulator against the CPU solver, compiled to
PTX for an H100, and the command line's answer when there is no device.

The bars. The GPU sums each particle's pairs in the gather order, the CPU each pair once into both particles
(tests/test_pair_rhs.py): the same terms reassociated, which differ by about k ulp of the sum of the terms'
magnitudes (k ~ 30-60 neighbours); the rates' bar is 1e-12 of a row's largest magnitude, as in
test_pair_rhs, whose displacement test shows that moving one particle by 1e-9 dx exceeds it. After a few RK4
steps the round-off grows with the steps; the state's bar is 1e-10 of each row's scale, still far below any
physical change (a step moves a particle by about 0.1 dx, 1e-3 of the domain). The energy budget's powers are
summed by atomics in no fixed order: 1e-10 of their largest magnitude.
"""

import contextlib
import json
import os
import subprocess
import sys
import types
from pathlib import Path

import numba
import numpy as np
import pytest

from sphbench.cases import get_case

HERE = Path(__file__).parent
RATES = 1e-12
STATE = 1e-10
POWER = 1e-10
# numba-cuda's simulator and NVVM (the gpu-sim extra): without them these are skipped (conftest.py)
gpu_sim = pytest.mark.gpu_sim


@pytest.fixture(scope="module")
def simulated():
    """The simulator's comparison of every scene of gpu_simulated.py, run once (a subprocess: numba reads
    NUMBA_ENABLE_CUDASIM when it is imported)."""
    env = {**os.environ, "NUMBA_ENABLE_CUDASIM": "1"}
    done = subprocess.run([sys.executable, str(HERE / "gpu_simulated.py")], cwd=HERE, env=env,
                          capture_output=True, text=True, timeout=1800)
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


def _scenes():
    sys.path.insert(0, str(HERE))
    from gpu_simulated import CHOSEN
    return sorted(CHOSEN)


@gpu_sim
@pytest.mark.parametrize("label", _scenes())
def test_simulated_gpu_rates_agree_with_the_cpu(simulated, label):
    got = simulated[label]
    assert max(got["rates"]) < RATES, got
    if "power" in got:
        assert got["power"] < POWER, got
    if "reinitialised" in got:   # a weighted mean of ~30 densities: reassociated, a few ulp
        assert got["reinitialised"] < RATES, got


@gpu_sim
def test_simulated_gpu_run_stops_with_the_cpu_runs_diagnosis(simulated):
    got = simulated["diagnosis"]
    assert got["stable"] == [False, False], got
    cpu, gpu = got["diagnosis"]
    assert gpu["message"] == cpu["message"] and gpu["step"] == cpu["step"] and gpu["particle"] == cpu["particle"]
    assert got["last_good_x"] < STATE   # the state before the failed step, kept on both


@gpu_sim
def test_simulated_prefix_sums_are_exact(simulated):
    assert all(simulated["prefix sums"].values()), simulated["prefix sums"]


@gpu_sim
@pytest.mark.parametrize("label", [s for s in _scenes() if "piston" in s or s.startswith("hydrostatic")])
def test_simulated_gpu_steps_agree_with_the_cpu(simulated, label):
    got = simulated[label]
    assert got["stable"] == [True, True]
    assert max(got["state"]) < STATE, got
    assert max(got["probes"].values(), default=0.0) < STATE, got


def _without_a_device():
    """The environment of a subprocess that sees no CUDA device (skips where there is one)."""
    from numba import cuda
    if cuda.is_available():
        pytest.skip("a CUDA device is present")
    return {k: v for k, v in os.environ.items() if k != "NUMBA_ENABLE_CUDASIM"}


def test_cuda_without_a_device_exits_2_with_one_line(tmp_path):
    env = _without_a_device()
    done = subprocess.run([sys.executable, "-m", "sphbench.cli", "run", "hydrostatic", "--device", "cuda",
                           "--out", str(tmp_path / "r.h5")], env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "no CUDA device was found" in lines[0], done.stderr
    assert not (tmp_path / "r.h5").exists()


# ------------------------------------------------------------------------------ PTX for an H100 (sm_90)
class _HostArray(np.ndarray):
    """A host array standing in for a device array: nothing runs, the launches are only compiled."""

    def copy_to_host(self):
        return np.array(self)

    def copy_to_device(self, values):
        self[...] = values


class _PtxOnly:
    """A stand-in for numba.cuda that compiles every launch to PTX with its arguments' types."""

    def __init__(self, cc=(9, 0)):
        from numba import cuda
        self.cuda = cuda
        self.cc = cc
        self.compiled = {}

    def to_device(self, values):
        return np.array(values).view(_HostArray)

    @contextlib.contextmanager
    def device_of_the_cc(self):
        """numba-cuda compiles the device functions an overload builds (``core.specialise``) for the current
        device's compute capability, which it asks the driver for: here a device of ``cc`` answers."""
        import numba.cuda.dispatcher as dispatcher
        asked = dispatcher.get_current_device
        dispatcher.get_current_device = lambda: types.SimpleNamespace(compute_capability=self.cc)
        try:
            yield
        finally:
            dispatcher.get_current_device = asked

    def device_array(self, shape, dtype=np.float64):
        return np.zeros(shape, dtype).view(_HostArray)

    def jit(self, fn):
        ptx_only = self

        class Launch:
            def __getitem__(self, config):
                def launch(*args):
                    signature = tuple(numba.typeof(_plain(a)) for a in args)
                    if (fn.__name__, signature) not in ptx_only.compiled:
                        with ptx_only.device_of_the_cc():
                            ptx, _ = ptx_only.cuda.compile_ptx(fn, signature, cc=ptx_only.cc)
                        ptx_only.compiled[fn.__name__, signature] = len(ptx)
                return launch
        return Launch()


def _plain(value):
    if isinstance(value, tuple):
        items = [_plain(v) for v in value]
        return type(value)(*items) if hasattr(value, "_fields") else tuple(items)
    return np.asarray(value) if isinstance(value, np.ndarray) else value


def _toolkit_or_skip():
    try:
        from numba import cuda
        cuda.compile_ptx(lambda a: None, (numba.float64[::1],), cc=(9, 0))
    except Exception as err:   # numba-cuda or its NVVM/NVRTC wheels missing ('.[cuda]' installs them)
        pytest.skip(f"numba-cuda cannot compile PTX here: {type(err).__name__}: {str(err).splitlines()[0][:120]}")


PTX_SCENES = {   # between them every feature the kernels prune
    "soliton: Rusanov with hydrostatic correction, moving piston, concave corners": ("soliton", {}),
    "two-phase tank: delta-SPH per phase, viscosity": ("hydrostatic2", {"diffusion": "delta", "viscosity": 0.05}),
    "bubble: Chen's plain gradient, density floor": ("bubble", {"interface": "chen"}),
    "step: convex corner visibility": ("step", None),
    "jet: energy budget, Wendland": ("jet", {"kernel": "wendland", "viscosity": 0.05}),
}


@gpu_sim
@pytest.mark.parametrize("label", sorted(PTX_SCENES))
def test_every_kernel_compiles_to_ptx_for_an_h100(label):
    """In a fresh process. In a full run, in a worker that had run other test files first, numba-cuda once
    failed to type the pair terms' overloads (``core.specialise``) for two of these scenes; alone, and in a
    process that first compiled the same terms for the CPU, they compile. A known defect, not yet isolated."""
    _toolkit_or_skip()
    code = f"import sys; sys.path.insert(0, {str(HERE)!r}); import test_gpu; test_gpu._compile_every_kernel({label!r})"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600, cwd=HERE.parent)
    assert out.returncode == 0, out.stderr[-3000:]


def _compile_every_kernel(label):
    """Compile every kernel of a PTX_SCENES scene to PTX for an H100 (no device needed)."""
    from sphbench.gpu.solver import CudaSolver
    name, overrides = PTX_SCENES[label]
    if overrides is None:
        sys.path.insert(0, str(HERE))
        from test_pair_rhs import _step_scene
        scene = _step_scene()
    else:
        case = get_case(name)
        scene = case.build(case.resolve({**case.ladder("ci")[0], **overrides}))
    ptx = _PtxOnly()
    solver = CudaSolver(scene, cuda=ptx, ghost_capacity=64)
    p = scene.particles
    solver.load(np.stack((p.x, p.y, p.u, p.v, p.rho)))
    solver.step(0.0, scene.time_step(), reflect=True, check_walls=True)
    solver.reinitialise_density(0.0)
    values = np.zeros(2 * 256 + 1, np.int64)   # a scan of more than one block, whatever the scene's size
    solver._scan(ptx.to_device(values), ptx.device_array(values.size + 1, np.int64))
    names = {k for k, _ in ptx.compiled}
    assert names >= {"count_ghosts", "emit_ghosts", "scan_blocks", "add_block_offsets", "bin_particles", "scatter",
                     "sort_cells", "assemble", "rhs", "stage_state", "combine", "monitor", "reflect", "crossings",
                     "reinitialise"}, names
    assert all(size > 0 for size in ptx.compiled.values())


def test_gpu_benchmark_without_a_device_exits_2():
    env = _without_a_device()
    done = subprocess.run([sys.executable, str(HERE.parent / "benchmarks" / "gpu_throughput.py")], env=env,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 2 and "no CUDA device was found" in done.stderr, done.stderr


def test_the_fixed_grid_covers_the_domain_and_one_support_around_it():
    from sphbench.core.neighbours import cell_coords
    from sphbench.gpu.solver import fixed_grid
    domain, radius = (-1.0, 3.0, 0.0, 1.5), 0.07
    xmin, ymin, size, ncx, ncy = fixed_grid(domain, radius, 10_000)
    assert size >= radius
    for px in (domain[0] - radius, domain[1] + radius):
        for py in (domain[2] - radius, domain[3] + radius):
            cx, cy = int((px - xmin) / size), int((py - ymin) / size)   # unclamped
            assert 0 <= cx < ncx and 0 <= cy < ncy
            assert cell_coords(px, py, xmin, ymin, size, ncx, ncy) == (cx, cy)
    # a huge domain for few particles: cells coarsened (never smaller than the support), grid bounded
    xmin, ymin, size, ncx, ncy = fixed_grid((0.0, 1e4, 0.0, 1e4), radius, 100)
    assert size >= radius and ncx * ncy <= 64 * 100 + 1024
