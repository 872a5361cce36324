"""Every bar has a nameable source and none comes from sphbench's own runs: each barred metric's source
declares its kind (a derivation or theory, a reference's own accuracy, an experiment, an independent
simulation or publication), and neither that source nor the code and module constants its bar reads cite
this code's ladders, runs or fits to them."""

import ast
import importlib.util
import inspect
import re
import sys
import textwrap

import pytest

from sphbench.cases import CASES, get_case
from sphbench.cases.base import MetricSpec

KINDS = {
    "derivation": r"\bderivation\b|\btheory\b|potential flow",
    "reference accuracy": r"reference's (own|accuracy)|own error estimate|\breferences\.\w+",
    "experiment": r"experiment",
    "independent simulation": r"independent simulation|et al\. \(\d{4}\)",
}
# what a bar from this code's own output says of itself
OWN_RUNS = re.compile(r"ci[ -]ladder|this code's|sphbench's own|own (runs|ladder)|error law|polyfit|"
                      r"fit(ted)? (to|of) (the|this|its|a) (ladder|runs?|errors)|measured (once )?on the", re.I)


def declared_kinds(source: str) -> list[str]:
    return [kind for kind, words in KINDS.items() if re.search(words, source, re.I)]


def _is_barred(spec: MetricSpec) -> bool:
    return spec.tolerance is not None or spec.extrapolated_bar is not None


def _module_globals_read(func) -> list[str]:
    """Source texts of ``func`` and of every function and constant of its module it reads, transitively:
    a constant's text is its assignment with the comment lines right above it."""
    module = inspect.getmodule(func)
    text = inspect.getsource(module)
    lines = text.splitlines()
    defined = {}
    for node in ast.parse(text).body:
        names = []
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            names = [node.name]
        elif isinstance(node, (ast.Assign, ast.AnnAssign)):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            names = [t.id for t in targets if isinstance(t, ast.Name)]
        start = node.lineno - 1
        while start > 0 and lines[start - 1].lstrip().startswith("#"):
            start -= 1
        for name in names:
            defined[name] = (node, "\n".join(lines[start:node.end_lineno]))
    seen, todo, texts = set(), [func.__name__], []
    while todo:
        name = todo.pop()
        if name in seen or name not in defined:
            continue
        seen.add(name)
        node, said = defined[name]
        if isinstance(node, ast.ClassDef):   # the case's class: its methods are no bar's input
            continue
        texts.append(said)
        todo += [n.id for n in ast.walk(node) if isinstance(n, ast.Name)]
    return texts


def own_run_citations(spec: MetricSpec) -> list[str]:
    """The texts behind a barred metric's bar that cite this code's own runs (empty: none)."""
    texts = [spec.source, spec.extrapolated_source]
    for bar in (spec.tolerance, spec.extrapolated_bar):
        if callable(bar):
            texts += _module_globals_read(bar)
    return [m.group(0) for t in texts for m in [OWN_RUNS.search(t)] if m]


BARRED = [(name, spec) for name in CASES for spec in get_case(name).metrics if _is_barred(spec)]


@pytest.mark.parametrize("case, spec", BARRED, ids=[f"{c}.{s.name}" for c, s in BARRED])
def test_every_bar_declares_a_kind_of_source(case, spec):
    assert declared_kinds(spec.source) or (spec.tolerance is None and declared_kinds(spec.extrapolated_source)), \
        f"{case}.{spec.name}: the bar's source names no kind ({', '.join(KINDS)}): {spec.source}"
    if spec.extrapolated_bar is not None:
        assert declared_kinds(spec.extrapolated_source), f"{case}.{spec.name}: {spec.extrapolated_source}"


@pytest.mark.parametrize("case, spec", BARRED, ids=[f"{c}.{s.name}" for c, s in BARRED])
def test_no_bar_comes_from_sphbench_own_runs(case, spec):
    assert not own_run_citations(spec), f"{case}.{spec.name}: {own_run_citations(spec)}"


DOCTORED = '''
import numpy as np

CI_DX = (0.1, 0.075, 0.05)
# the allowance: a least-squares law of the errors, measured once on the ci ladder
CI_ERRORS = (0.1652, 0.0955, 0.0818)


def law():
    return np.polyfit(np.log(CI_DX), np.log(CI_ERRORS), 1)


def bar(params):
    """Wu's accuracy + 1.2 x the law."""
    p, c = law()
    return 1.2 * np.exp(c) * params["dx"] ** p
'''


def test_the_checks_catch_a_bar_fitted_to_this_code_s_ladder(tmp_path, monkeypatch):
    """The jet's former bar, rebuilt in a throwaway module: its constant's comment and its fit are caught even
    under a source that declares a kind and cites nothing of the ladder; a source that names no kind fails."""
    path = tmp_path / "doctored_case.py"
    path.write_text(textwrap.dedent(DOCTORED))
    spec_of = importlib.util.spec_from_file_location("doctored_case", path)
    module = importlib.util.module_from_spec(spec_of)
    monkeypatch.setitem(sys.modules, "doctored_case", module)
    spec_of.loader.exec_module(module)
    doctored = MetricSpec("wall_pressure_l2", "", "", tolerance=module.bar,
                          source="Wu's own error estimate + a discretisation allowance")
    assert declared_kinds(doctored.source) == ["reference accuracy"]
    assert sorted(own_run_citations(doctored)) == ["measured once on the", "polyfit"]   # CI_ERRORS' comment, law()
    plain = MetricSpec("x", "", "", tolerance=0.1, source="1.2 C (dx/S)^p of the ci ladder's error law")
    assert own_run_citations(plain) and not declared_kinds("a bar of 0.1")
