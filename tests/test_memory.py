"""An evaluation's temporaries reuse freed memory instead of faulting in new pages (sphbench.core.memory).

The bar: at most 10 page faults per evaluation on the dam break with 20 000 particles, after two warm-up
evaluations. Its temporaries are about 3.5 MB, some 850 pages of 4 KiB, and re-mapping any one array of them
(20 000 numbers, 40 pages) exceeds it. With glibc's thresholds fixed at their initial values the same
evaluation takes about 930 faults (measured; about 260 an evaluation over a whole run under glibc's adaptive
thresholds), which the second test shows failing the bar.
"""

import os
import platform
import subprocess
import sys

import pytest

BAR = 10

PROBE = """
import resource
import numpy as np
from sphbench.cases import get_case
from sphbench.core.solver import Solver
case = get_case("dambreak")
scene = case.build(case.resolve({"dx": 0.006, "kernel": "wendland"}))
solver = Solver(scene)
p = scene.particles
state = np.stack((p.x, p.y, p.u, p.v, p.rho)).astype(np.float64)
for _ in range(2):
    solver.derivatives(0.0, state)
before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
for _ in range(5):
    solver.derivatives(0.0, state)
print((resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before) / 5)
"""

glibc_only = pytest.mark.skipif(platform.system() != "Linux" or platform.libc_ver()[0] != "glibc",
                                reason="glibc's malloc thresholds")


def faults_per_evaluation(**env):
    clean = {k: v for k, v in os.environ.items() if not k.startswith("MALLOC_")}
    done = subprocess.run([sys.executable, "-c", PROBE], env={**clean, "NUMBA_NUM_THREADS": "1", **env},
                          capture_output=True, text=True, check=True)
    return float(done.stdout.split()[-1])


@glibc_only
def test_an_evaluation_faults_in_no_new_pages():
    assert faults_per_evaluation() <= BAR


@glibc_only
def test_the_bar_fails_with_glibcs_default_thresholds():
    # a user's MALLOC_TRIM_THRESHOLD_ makes keep_freed_memory stand aside: here glibc's initial value, 128 KiB
    assert faults_per_evaluation(MALLOC_TRIM_THRESHOLD_="131072") > BAR
