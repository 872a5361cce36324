"""What the time loop carries from one step to the next, in one record: the loop reads and updates it, and a
checkpoint is this record written to disk (``sphbench.run.checkpoint``), so nothing is listed twice.

The particle masses and phases are not in it: the loop re-sorts the particles, but their masses and phases
in the current order are always the scene's taken at ``ids``, so a resumed solver re-sorts itself by ``ids``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from sphbench.run.result import Snapshot


@dataclass(eq=False)
class LoopState:
    t: float                              # simulated time reached (s)
    step: int                             # steps taken
    state: np.ndarray                     # (5, n) rows x, y, u, v, rho, in the current particle order
    ids: np.ndarray                       # scene index of each particle in the current order
    next_output: float                    # next probe sampling time (s)
    pending_snapshots: list = field(default_factory=list)    # snapshot times still to come (s)
    snapshots: list = field(default_factory=list)            # Snapshot records taken so far
    output_times: list = field(default_factory=list)         # probe sampling times so far (s)
    probe_rows: dict = field(default_factory=dict)           # probe name -> one row per sampling time
    diagnostic_rows: dict = field(default_factory=dict)      # diagnostic name -> one row per sampling time
    ghosts_total: float = 0.0             # ghosts summed over the sampling times (for their mean)
    outputs: int = 0                      # sampling times so far
    reflections: int = 0                  # particles sent back from a shallow wall crossing
    reflection_energy: float = 0.0        # J/m those reflections gave the fluid (the energy budget's share)
    budget_work: np.ndarray | None = None  # work done on the fluid by walls, viscosity, diffusion (J/m)
    rhs_evaluations: int = 0              # right-hand sides evaluated in the loop
    loop_time: float = 0.0                # loop seconds of the earlier pieces of an interrupted run

    def take_snapshot(self, arrays: dict) -> None:
        self.snapshots.append(Snapshot(self.t, arrays))
        self.pending_snapshots.pop(0)
