"""docs/adding_a_term.md's example, applied: a new pair term is one scheme field, one function in core/terms.py
and its line there, and the CPU's symmetric sweep and the gather form the CUDA kernels run both compute it.

The page's code blocks are applied, in order, at the anchors below to a copy of the package (so the page and the
test cannot drift apart); a subprocess on that copy then checks the term's effect. Slow: the copy compiles the
right-hand side afresh (about a minute)."""

import os
import re
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from test_pair_rhs import ROUND_OFF

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "adding_a_term.md"

# (file, anchor, where the page's next code block goes): "after" the anchor's line, "before" it, or "replace"
# (the anchor's line itself becomes the block, the anchor given the comma the page asks for)
EDITS = [
    ("sphbench/core/scheme.py", "    density_floor: float = 0.0\n", "after"),
    ("sphbench/core/scheme.py", "    density_floor: float           # EOS evaluated at max(rho, floor rho0); 0 = no floor\n",
     "after"),
    ("sphbench/core/scheme.py", "            density_floor=float(self.density_floor))\n", "replace"),
    ("sphbench/core/terms.py", "@by_types\ndef pair_rates", "before"),
    ("sphbench/core/terms.py", '    DELTA = given(terms, "delta")\n', "after"),
    ("sphbench/core/terms.py", "        cont_a, cont_b = continuity(own, other, pair)\n", "before"),
]

CHECK = textwrap.dedent("""
    import numpy as np
    from sphbench.cases import get_case
    from sphbench.core.solver import Solver
    from sphbench.core.scheme import Scheme
    import dataclasses, sys
    import sphbench
    assert sphbench.__file__.startswith(sys.argv[2]), sphbench.__file__   # the edited copy, not this tree
    sys.path.insert(0, sys.argv[1])
    from gather_rhs import gather_derivatives
    case = get_case("hydrostatic")
    rates = {}
    for k in (0.0, 0.05):
        params = case.resolve(case.ladder("ci")[0])
        scene = case.build(params)
        scene.scheme = dataclasses.replace(scene.scheme, relaxation=k)
        p = scene.particles
        rng = np.random.default_rng(1)
        state = np.stack((p.x, p.y, p.u, p.v, p.rho * (1.0 + 1e-3 * rng.standard_normal(p.count))))
        solver = Solver(scene)
        symmetric, _ = solver.derivatives(0.0, state)
        gathered, _ = gather_derivatives(solver, 0.0, state)
        rates[k] = symmetric
        scale = np.abs(symmetric[4]).max()
        print("agree", float(np.abs(symmetric[4] - gathered[4]).max() / scale))
    print("change", float(np.abs(rates[0.05][4] - rates[0.0][4]).max() / np.abs(rates[0.0][4]).max()))
""")


def _blocks(page: str) -> list[str]:
    return re.findall(r"```python\n(.*?)```", page, re.S)


def _apply(root: Path) -> set[str]:
    blocks = _blocks(PAGE.read_text(encoding="utf-8"))
    assert len(blocks) == len(EDITS), "docs/adding_a_term.md and this test's anchors disagree"
    for (name, anchor, where), block in zip(EDITS, blocks):
        path = root / name
        text = path.read_text(encoding="utf-8")
        assert text.count(anchor) == 1, f"anchor not found once in {name}: {anchor!r}"
        if where == "after":
            text = text.replace(anchor, anchor + block)
        elif where == "before":
            text = text.replace(anchor, block + anchor)
        else:
            text = text.replace(anchor, anchor.replace("))\n", "),\n") + block)
        path.write_text(text, encoding="utf-8")
    return {name for name, _, _ in EDITS}


@pytest.mark.slow
def test_the_example_term_is_two_package_files_and_runs_on_both_pair_loops(tmp_path):
    copy = tmp_path / "package"
    shutil.copytree(ROOT / "sphbench", copy / "sphbench", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(ROOT / "references", copy / "references", ignore=shutil.ignore_patterns("__pycache__"))
    touched = _apply(copy)
    assert touched == {"sphbench/core/scheme.py", "sphbench/core/terms.py"}
    env = {**os.environ, "PYTHONPATH": str(copy), "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    # run from tmp_path: ``python -c`` puts the working folder first on the path, ahead of PYTHONPATH
    out = subprocess.run([sys.executable, "-c", CHECK, str(ROOT / "tests"), str(copy)], env=env, capture_output=True,
                         text=True, timeout=900, cwd=tmp_path)
    assert out.returncode == 0, out.stderr[-3000:]
    agree = [float(line.split()[1]) for line in out.stdout.splitlines() if line.startswith("agree")]
    change = [float(line.split()[1]) for line in out.stdout.splitlines() if line.startswith("change")]
    assert len(agree) == 2 and max(agree) < ROUND_OFF   # the two pair loops' sums differ in their order only
    assert change[0] > 1e-3   # the term acts: k = 0.05 moves d rho/dt by far more than round-off
