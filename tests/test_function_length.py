"""No function in sphbench/ or references/ runs over 120 lines (decorators aside, its docstring counted)."""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LIMIT = 120


def long_functions(root: Path = ROOT) -> dict:
    """{(file, function): lines} of every function (methods and nested ones too) over LIMIT lines."""
    out = {}
    for top in ("sphbench", "references"):
        for path in sorted((root / top).rglob("*.py")):
            for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
                if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    lines = node.end_lineno - node.lineno + 1
                    if lines > LIMIT:
                        out[(path.relative_to(root).as_posix(), node.name)] = lines
    return out


def test_no_function_is_over_120_lines():
    assert long_functions() == {}


def test_a_long_function_is_found(tmp_path):
    """A planted 121-line function is named; a 120-line one and its decorator's line are not counted."""
    body = "\n".join(f"    x{k} = {k}" for k in range(LIMIT - 1))
    (tmp_path / "sphbench").mkdir()
    (tmp_path / "sphbench" / "long.py").write_text(f"@staticmethod\ndef fits():\n{body}\n\n\n"
                                                    f"def too_long():\n{body}\n    return x0\n")
    assert long_functions(tmp_path) == {("sphbench/long.py", "too_long"): LIMIT + 1}
