"""The report a GPU step leaves in device memory for the host: one small array, read once a step."""

from __future__ import annotations

BIG = 2.0 ** 62     # "none found" for the report's atomic minima

# its slots
FIRST_NAN, FIRST_PROBLEM, FIRST_CROSSING, REFLECTED, REFLECTION_ENERGY, GHOSTS_NEEDED = range(6)


def empty_report() -> list:
    return [BIG, BIG, BIG, 0.0, 0.0, 0.0]


def report_flags(report):
    """(problem found, reflections, reflection energy) of a step's report."""
    problem = report[FIRST_PROBLEM] < BIG or report[FIRST_CROSSING] < BIG
    return problem, int(report[REFLECTED]), float(report[REFLECTION_ENERGY])
