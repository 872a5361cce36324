"""A run's progress as its user sees it, and durations written the way a reader expects them."""

from __future__ import annotations

import math
import sys
import time


def duration(seconds: float) -> str:
    """A wall time in the unit a reader expects: "42 s" below two minutes, "10 min" below two hours, then "4.0 h";
    "an unknown time" where it cannot be known (a rate of zero)."""
    if not math.isfinite(seconds):
        return "an unknown time"
    if seconds < 120:
        return f"{seconds:.0f} s"
    return f"{seconds / 60:.0f} min" if seconds < 7200 else f"{seconds / 3600:.1f} h"


class Progress:
    """The run's progress over simulated time: a tqdm bar with steps/s on a terminal (or when forced), and
    where stderr is not a terminal (a log file, a batch job) a plain line every ``log_every`` seconds of wall
    time with the simulated time, steps/s and the time left, so a run of hours shows it is alive."""

    log_every = 60.0

    def __init__(self, t_end, enabled, label=""):
        self.bar = None
        self.log = False
        self.t_end, self.label = t_end, label
        if enabled is None:
            enabled = sys.stderr.isatty()
            self.log = not enabled
        if enabled:
            from tqdm import tqdm
            self.bar = tqdm(total=t_end, unit="s(sim)", unit_scale=False, dynamic_ncols=True, leave=True,
                            bar_format="{l_bar}{bar}| t={n:.4g}/{total:.4g} s [{elapsed}<{remaining}{postfix}]")
        self.last = time.perf_counter()
        self.start = None   # (t, step, wall clock) at this process's first update: a resumed run's rate is its own

    def update(self, t, step):
        if self.bar is None and not self.log:
            return
        now = time.perf_counter()
        if self.start is None:
            self.start = (t, step, now)
        if now - self.last < (0.2 if self.bar is not None else self.log_every):
            return
        self.last = now
        t_start, step_start, wall_start = self.start
        elapsed = max(now - wall_start, 1e-9)
        rate = (step - step_start) / elapsed
        if self.bar is not None:
            self.bar.n = t
            self.bar.set_postfix_str(f"{rate:.1f} steps/s", refresh=True)
            return
        speed = (t - t_start) / elapsed   # simulated seconds per wall second
        left = (self.t_end - t) / speed if speed > 0 else float("inf")
        print(f"sphbench: {self.label} t = {t:.4g}/{self.t_end:.4g} s, step {step}, {rate:.1f} steps/s, "
              f"{duration(left)} left", file=sys.stderr, flush=True)

    def close(self, t):
        if self.bar is not None:
            self.bar.n = t
            self.bar.refresh()
            self.bar.close()
