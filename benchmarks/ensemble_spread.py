"""Which metrics are chaotic: each metric's spread over round-off twins (``sphbench.run.twins``) against its bar.

    python benchmarks/ensemble_spread.py CASE [--twins 6] [--set KEY=VALUE ...] [--out DIR]

Runs the twins with ``sphbench.api.run_ensemble`` (a twin finished earlier in ``--out`` is read back, not run
again) and prints, per metric, the twins' values and errors (min, median, max), the bar, and the spread of
the errors (max - min) as a fraction of the bar. The rule (docs/results/ensembles.md): a metric is chaotic
where that spread exceeds ``RULE`` of its bar, or, for a band (bar 0 on the distance outside the band,
``references.kimmoun``), where the spread of its values exceeds ``RULE`` of the band's width.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import warnings

import numpy as np

from sphbench import api

RULE = 0.10   # a spread over round-off twins above 10 % of the bar: one run's verdict is not the scheme's


def band_width(case, name):
    if case != "beach":
        return None
    from references import kimmoun
    record = {r.name: r for r in kimmoun.EXPERIMENT}.get(name)
    if record is None or record.low is None or record.high is None:
        return None
    return record.high - record.low


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("case")
    ap.add_argument("--twins", type=int, default=6)
    ap.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--out", default=None)
    args = ap.parse_args(argv)
    params = dict(s.split("=", 1) for s in args.sets)
    ens = api.run_ensemble(args.case, params, args.twins, out=args.out,
                           each=lambda r: print(f"  twin {r.parameters['twin']}: {r.result.steps} steps, loop "
                                                f"{r.result.loop_time_s:.1f} s, {r.path}", flush=True))
    print(f"{args.case} {params}, {args.twins} twins; {platform.processor() or platform.machine()}, "
          f"load {os.getloadavg()[0]:.2f}; summary {ens.path}")
    print(f"{'metric':<20} {'bar':>9} {'err min':>10} {'err med':>10} {'err max':>10} {'spread/bar':>10} "
          f"{'value min':>10} {'value max':>10}  twins  ensemble       chaotic")
    from sphbench.evaluation.scoring import verdict_of
    warnings.filterwarnings("ignore", "All-NaN slice", RuntimeWarning)   # a metric no twin produced: nan
    for j in ens.judgements:
        errors = np.array([math.nan if e is None else e for e in j["errors"]])
        values = np.array([math.nan if v is None else v for v in j["values"]])
        bar = j["tolerance"]
        spread = np.nanmax(errors) - np.nanmin(errors) if np.isfinite(errors).any() else math.nan
        width = band_width(args.case, j["name"])
        if bar is None:
            ratio, rule = math.nan, "reported"
        elif bar > 0:
            ratio = spread / bar
            rule = "yes" if ratio > RULE or np.isnan(errors).any() != np.isnan(errors).all() else "no"
        else:   # a band: the values' spread against its width
            vspread = np.nanmax(values) - np.nanmin(values)
            ratio = vspread / width if width else math.nan
            rule = "yes" if ratio > RULE else "no"
        twins = "".join(verdict_of(None if bar is None else bool(e <= bar))[0].upper() for e in errors)
        print(f"{j['name']:<20} {bar if bar is not None else '-':>9.4g} {np.nanmin(errors):>10.4g} "
              f"{np.nanmedian(errors):>10.4g} {np.nanmax(errors):>10.4g} {ratio:>10.3g} "
              f"{np.nanmin(values):>10.4g} {np.nanmax(values):>10.4g}  {twins:<6} {j['verdict']:<14} {rule}"
              if bar is not None else
              f"{j['name']:<20} {'-':>9} {np.nanmin(errors):>10.4g} {np.nanmedian(errors):>10.4g} "
              f"{np.nanmax(errors):>10.4g} {'-':>10} {np.nanmin(values):>10.4g} {np.nanmax(values):>10.4g}  "
              f"{twins:<6} {j['verdict']:<14} {rule}")


if __name__ == "__main__":
    main()
