"""The layers' rules over every import of the package, module-level and deferred alike (README's layout):

    references   the independent solutions and data: import nothing of sphbench
    core         the solver: none of run, evaluation, cases, workflow, campaign, api, cli
    gpu          the CUDA backend of the solver: none of run and above
    run          a scene's run and its files: none of cases, workflow, campaign, api, cli
    evaluation   scores, ladders, falsification: none of cases, workflow, campaign, api, cli
    cases        the benchmark cases: none of workflow, campaign, api, cli
    workflow     a case's run as a user asks for it: none of campaign, api, cli
    campaign     stores, sweeps, report: none of api, cli
    api, cli     the front ends; nothing imports cli

run and evaluation may import each other (a run records what evaluation reads; evaluation reads results).
``usage``, ``user_paths`` and ``compiled_cache`` are utilities any layer may use; they import no layer above
run themselves.
"""

import ast
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
UTILITIES = ("usage", "user_paths", "compiled_cache", "__main__")
FORBIDDEN = {
    "core": {"run", "evaluation", "cases", "workflow", "campaign", "api", "cli"},
    "gpu": {"run", "evaluation", "cases", "workflow", "campaign", "api", "cli"},
    "run": {"cases", "workflow", "campaign", "api", "cli"},
    "evaluation": {"cases", "workflow", "campaign", "api", "cli"},
    "cases": {"workflow", "campaign", "api", "cli"},
    "workflow": {"campaign", "api", "cli"},
    "campaign": {"api", "cli"},
    "api": {"cli"},
    "usage": {"run", "evaluation", "cases", "workflow", "campaign", "api", "cli"},
    "user_paths": {"evaluation", "cases", "workflow", "campaign", "api", "cli"},
    "compiled_cache": {"run", "evaluation", "cases", "workflow", "campaign", "api", "cli"},
}


def _layer(module: str) -> str | None:
    """The layer of a module name: ``references``, a subpackage or top module of sphbench, or None (outside)."""
    parts = module.split(".")
    if parts[0] == "references":
        return "references"
    if parts[0] != "sphbench":
        return None
    return parts[1] if len(parts) > 1 else "sphbench"


def _imports(path: Path, module: str) -> list[tuple[str, int]]:
    """(imported module, line) of every import statement in the file, relative ones resolved."""
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    out = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out += [(alias.name, node.lineno) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[:len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module
            # ``from sphbench import api`` imports the module sphbench.api
            out += [(f"{target}.{alias.name}" if target in ("sphbench", "sphbench.run") else target, node.lineno)
                    for alias in node.names]
    return out


def _modules():
    for top in ("sphbench", "references"):
        for path in sorted((ROOT / top).rglob("*.py")):
            parts = path.relative_to(ROOT).with_suffix("").parts
            yield path, ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def violations() -> list[str]:
    out = []
    for path, module in _modules():
        mine = _layer(module)
        for target, line in _imports(path, module):
            theirs = _layer(target)
            if theirs is None or theirs == mine:
                continue
            if mine == "references":
                out.append(f"{module}:{line} imports {target}: references may not import sphbench")
            elif theirs == "cli" and mine != "__main__":
                out.append(f"{module}:{line} imports {target}: nothing imports the command line")
            elif theirs in FORBIDDEN.get(mine, ()):
                out.append(f"{module}:{line} imports {target}: {mine} may not import {theirs}")
    return out


def test_no_import_runs_back_up_a_layer():
    assert violations() == []


@pytest.mark.parametrize("module, source, complaint", [
    ("sphbench.run.example", "from sphbench.cases.base import CaseError", "run may not import cases"),
    ("sphbench.core.example", "def f():\n    from sphbench.run import result", "core may not import run"),
    ("sphbench.evaluation.example", "from sphbench.workflow import external", "evaluation may not import workflow"),
    ("references.example", "import sphbench.core.eos", "references may not import sphbench"),
    ("sphbench.campaign.example", "from sphbench import cli", "nothing imports the command line"),
])
def test_the_rules_catch_an_arrow_back_up(tmp_path, monkeypatch, module, source, complaint):
    """A module planted in a layer with a forbidden import, deferred or not, is named with its line."""
    parts = module.split(".")
    planted = tmp_path.joinpath(*parts[:-1], parts[-1] + ".py")
    planted.parent.mkdir(parents=True)
    planted.write_text(source + "\n")
    monkeypatch.setattr(sys.modules[__name__], "_modules", lambda: iter([(planted, module)]))
    (found,) = violations()
    assert found.startswith(f"{module}:") and complaint in found
