"""Run by tests/test_gpu.py in a subprocess with NUMBA_ENABLE_CUDASIM=1 (numba reads it at import): the CUDA
backend on numba's simulator against the CPU solver, on small scenes. Prints one JSON object.

For each scene: the largest difference of each rate row over that row's largest magnitude, for a jittered
state (every term nonzero), and after a few RK4 steps the largest difference of each state row over its
scale (domain size for positions, the largest sound speed for velocities, rho0 for density)."""

import json
import sys

import numpy as np

from test_pair_rhs import SCENES, _case_scene, _perturbed_state
from sphbench.core.eos import EquationOfState
from sphbench.core.scene import Particles, Scene
from sphbench.core.scheme import Scheme
from sphbench.core.solver import Solver
from sphbench.core.walls import PrescribedMotion, Wall, box_walls
from sphbench.gpu.solver import CudaSolver
from sphbench.run.runner import simulate



def _piston_scene(max_mach=0.5):
    """A small tank whose left wall oscillates (velocity and acceleration both nonzero): the moving wall's
    ghosts and its concave corner with the bottom, at a size the simulator runs in seconds."""
    eos = EquationOfState(rho0=1000.0, c0=20.0)
    dx = 0.05
    x, y = np.meshgrid((np.arange(12) + 0.5) * dx, (np.arange(8) + 0.5) * dx)
    x, y = x.ravel(), y.ravel()
    n = x.size
    walls = box_walls(0.0, 0.6, 0.0, 0.6)
    walls[2] = Wall((0.0, 0.6), (0.0, 0.0), name="piston", motion=PrescribedMotion(
        (1.0, 0.0), lambda t: 0.01 * np.sin(20.0 * t), lambda t: 0.2 * np.cos(20.0 * t),
        lambda t: -4.0 * np.sin(20.0 * t), label="sine"))
    return Scene(name="piston", particles=Particles(x, y, np.zeros(n), np.zeros(n), np.full(n, 1000.0),
                                                    np.full(n, 1000.0 * dx * dx)),
                 eos=eos, dx=dx, t_end=1.0, domain=(-0.2, 0.8, -0.2, 0.8), walls=walls, gravity=(0.0, -9.81),
                 scheme=Scheme(kernel="wendland", diffusion="rusanov", viscosity=0.05, max_mach=max_mach))


def diagnosis_check():
    """A run stopped by the monitor (a Mach limit the piston exceeds in its first steps): the diagnosis of
    the simulated GPU run and the CPU run, and their last good states' largest difference."""
    scene = _piston_scene(max_mach=2e-3)
    scene.t_end = 5 * scene.time_step()
    runs = [simulate(scene, device=d, progress=False) for d in ("cpu", "cuda")]
    a, b = (r.final_state["x"][np.argsort(r.final_state["id"])] for r in runs)
    return {"stable": [r.stable for r in runs], "diagnosis": [r.diagnosis for r in runs],
            "last_good_x": float(np.max(np.abs(a - b)))}


SCENES = {
    **{label: SCENES[label] for label in ("hydrostatic, delta-SPH (ghost gradient maps)", "step, convex corner",
                                          "two-phase tank, delta-SPH per phase and phase-pair viscosity",
                                          "dambreak, Wendland and viscosity")},
    "jet, energy budget with viscosity": lambda: _case_scene("jet", kernel="wendland", viscosity=0.05, dx=0.2),
    "tank, oscillating piston (Rusanov, hydrostatic correction)": _piston_scene,
}
# scene label -> RK4 steps to compare (0: the derivatives only)
CHOSEN = {label: 0 for label in SCENES}
CHOSEN["hydrostatic, delta-SPH (ghost gradient maps)"] = 2
CHOSEN["tank, oscillating piston (Rusanov, hydrostatic correction)"] = 3
# Chen et al.'s density re-initialisation compared too (two phases: the other phase's density from its
# pressure; the convex corner: the visibility rule)
REINITIALISED = ("two-phase tank, delta-SPH per phase and phase-pair viscosity", "step, convex corner")


def scan_check():
    """The device prefix sum against numpy's, at sizes around one and two blocks (two levels)."""
    from numba import cuda
    from sphbench.gpu.kernels import SCAN_BLOCK
    solver = CudaSolver(SCENES["hydrostatic, delta-SPH (ghost gradient maps)"]())
    rng = np.random.default_rng(0)
    right = {}
    for size in (1, 5, SCAN_BLOCK, SCAN_BLOCK + 1, 2 * SCAN_BLOCK + 3):
        values = rng.integers(0, 5, size)
        sums = cuda.device_array(size + 1, np.int64)
        solver._scan(cuda.to_device(values), sums)
        right[size] = bool(np.array_equal(sums.copy_to_host(), np.concatenate(([0], np.cumsum(values)))))
    return right


def _rows(a, b, scale):
    return [float(v) for v in np.max(np.abs(a - b), axis=1) / scale]


def compare(label, steps):
    scene = SCENES[label]()
    cpu = Solver(scene)
    state = _perturbed_state(scene)
    expected = cpu.derivatives(0.01, state)[0]
    power_expected = cpu.power
    got, power = CudaSolver(scene, cpu).derivatives(0.01, state)
    out = {"particles": scene.particles.count,
           "rates": _rows(got, expected, np.maximum(np.max(np.abs(expected), axis=1), 1e-300))}
    if power is not None:
        out["power"] = float(np.max(np.abs(power - power_expected)) / np.max(np.abs(power_expected)))
    if label in REINITIALISED:
        gpu = CudaSolver(scene, cpu)
        gpu.load(state)
        gpu.reinitialise_density(0.01)
        rho = cpu.reinitialised_density(0.01, state)
        out["reinitialised"] = float(np.max(np.abs(gpu.host_state()[4] - rho)) / np.max(np.abs(rho)))
    if steps:
        scene.t_end = steps * scene.time_step()
        scene.output_interval = scene.t_end
        runs = [simulate(scene, device=d, progress=False) for d in ("cpu", "cuda")]
        a, b = (np.stack([r.final_state[k][np.argsort(r.final_state["id"])] for k in ("x", "y", "u", "v", "rho")])
                for r in runs)
        xmin, xmax, ymin, ymax = scene.domain
        scale = np.array([[xmax - xmin], [ymax - ymin], [scene.max_sound_speed], [scene.max_sound_speed],
                          [scene.eos.rho0]])
        out["steps"] = steps
        out["state"] = [float(v) for v in np.max(np.abs(a - b), axis=1) / scale[:, 0]]
        out["stable"] = [r.stable for r in runs]
        out["probes"] = {name: float(np.max(np.abs(s.values - runs[1].probes[name].values))
                                     / max(np.max(np.abs(s.values)), 1e-300))
                         for name, s in runs[0].probes.items()}
    return out


if __name__ == "__main__":
    labels = sys.argv[1:] or list(CHOSEN)
    out = {label: compare(label, CHOSEN[label]) for label in labels}
    out["prefix sums"] = scan_check()
    out["diagnosis"] = diagnosis_check()
    print(json.dumps(out))
