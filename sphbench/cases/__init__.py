"""The benchmark cases, by name.

Each case's class registers itself when its module is imported (``Case.__init_subclass__``); every module of
this package is imported here, so a new case is one module and no registry line. ``CASES`` lists the cases in
the order of their names, the order of the command line's listings, the report and the tests.
"""

import importlib
import pkgutil

from .base import CASES, Case, CaseError

for _module in sorted(info.name for info in pkgutil.iter_modules(__path__)):
    importlib.import_module(f"{__name__}.{_module}")
# by name, whatever order the modules' imports of each other registered them in
for _name in sorted(CASES):
    CASES[_name] = CASES.pop(_name)


def get_case(name: str) -> Case:
    try:
        return CASES[name]
    except KeyError:
        raise CaseError(f"unknown case {name!r}; known cases: {', '.join(sorted(CASES))}") from None


__all__ = ["CASES", "Case", "CaseError", "get_case"]
