"""Runs are bitwise reproducible across thread counts: every parallel pass writes only its own slots."""

import os
import subprocess
import sys

import numpy as np
import pytest

SCRIPT = """
import sys
import numpy as np
from sphbench.cases import get_case
from sphbench.run.runner import simulate
case = get_case(sys.argv[1])
params = case.resolve(dict(kv.split("=", 1) for kv in sys.argv[3:]))
result = simulate(case.build(params), case=case.name, parameters=params, progress=False)
np.savez(sys.argv[2], **result.final_state)
"""


def _final_state(tmp_path, threads, case, *overrides):
    out = tmp_path / f"{case}_{threads}.npz"
    env = {**os.environ, "NUMBA_NUM_THREADS": str(threads)}
    subprocess.run([sys.executable, "-c", SCRIPT, case, str(out), *overrides], check=True, env=env, timeout=900)
    return dict(np.load(out))


@pytest.mark.parametrize("case,overrides", [
    ("hydrostatic", ("dx=0.1", "t_end=0.05", "diffusion=delta")),     # concave corners, ghost gradient maps
    ("soliton", ("dx=0.0166", "t_end=0.1")),                            # a moving piston wall
])
def test_final_state_is_bitwise_equal_on_one_and_two_threads(tmp_path, case, overrides):
    one = _final_state(tmp_path, 1, case, *overrides)
    two = _final_state(tmp_path, 2, case, *overrides)
    assert one.keys() == two.keys()
    for name in one:
        np.testing.assert_array_equal(one[name], two[name], err_msg=name)
