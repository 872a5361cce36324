"""The benchmark cases, by name."""

from .base import Case, CaseError
from .dambreak import DAMBREAK
from .hydrostatic import HYDROSTATIC
from .jet import JET
from .soliton import SOLITON

CASES = {case.name: case for case in (DAMBREAK, HYDROSTATIC, JET, SOLITON)}


def get_case(name: str) -> Case:
    try:
        return CASES[name]
    except KeyError:
        raise CaseError(f"unknown case {name!r}; known cases: {', '.join(sorted(CASES))}") from None


__all__ = ["CASES", "Case", "CaseError", "get_case"]
