"""Command line: ``sphbench list | describe | run | score | plot``.

Bad input exits with status 2 and one line naming the parameter and what is allowed; an unstable run exits
with status 3 after writing its result and printing its summary.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path

EXIT_BAD_INPUT = 2
EXIT_UNSTABLE = 3


class UsageError(Exception):
    pass


def _positive_float(name):
    def parse(text):
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a number, got {text!r}") from None
        if not (math.isfinite(value) and value > 0):
            raise argparse.ArgumentTypeError(f"{name} must be finite and > 0, got {text!r}")
        return value
    return parse


def _cfl(text):
    value = _positive_float("--cfl")(text)
    if value > 2.0:
        raise argparse.ArgumentTypeError(f"--cfl must be in (0, 2], got {text!r}")
    return value


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        sys.stderr.write(f"sphbench: error: {message}\n")
        raise SystemExit(EXIT_BAD_INPUT)


def build_parser():
    parser = _Parser(prog="sphbench", description="Validation benchmarks for 2D SPH of violent wave impacts")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    sub.add_parser("list", help="list the cases")
    d = sub.add_parser("describe", help="a case's parameters, ladders and metrics")
    d.add_argument("case")
    d.add_argument("--json", action="store_true")
    r = sub.add_parser("run", help="run a case (or a ladder of resolutions) and score it")
    r.add_argument("case")
    r.add_argument("--dx", type=_positive_float("--dx"))
    r.add_argument("--cfl", type=_cfl)
    r.add_argument("--t-end", dest="t_end", type=_positive_float("--t-end"))
    r.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE")
    r.add_argument("--ladder", help="run every rung of this ladder (ci, default, paper)")
    r.add_argument("--out", help="result file (.h5); with --ladder, a directory")
    r.add_argument("--json", action="store_true", help="print one JSON summary object as the last line")
    r.add_argument("--no-progress", action="store_true")
    s = sub.add_parser("score", help="score a result file against its reference")
    s.add_argument("file")
    s.add_argument("--json", action="store_true")
    e = sub.add_parser("export", help="CSV files of a result's probes and diagnostics")
    e.add_argument("file")
    e.add_argument("--out", help="output directory (default: beside the file)")
    p = sub.add_parser("plot", help="PNG plots of a result file")
    p.add_argument("file")
    p.add_argument("--out", help="output directory (default: beside the file)")
    return parser


def _overrides(args):
    overrides = {}
    for item in args.sets:
        if "=" not in item:
            raise UsageError(f"--set expects KEY=VALUE, got {item!r}")
        key, value = item.split("=", 1)
        overrides[key.strip()] = value.strip()
    for key in ("dx", "cfl", "t_end"):
        if getattr(args, key) is not None:
            overrides[key] = getattr(args, key)
    return overrides


def _check_writable(path: Path):
    parent = path.parent if path.parent != Path("") else Path(".")
    probe = parent
    while not probe.exists():
        probe = probe.parent
    if not probe.is_dir() or not os.access(probe, os.W_OK):
        raise UsageError(f"--out: cannot write to {path} (directory {probe} is not writable)")
    if path.exists() and path.is_dir():
        raise UsageError(f"--out: {path} is a directory, expected a .h5 file path")


def _default_out(case, params):
    return Path("results") / f"{case}_dx{params['dx']:g}.h5"


def _summary(case, params, result, path):
    return {
        "case": case, "parameters": params, "particles": result.particles, "ghosts": result.ghosts_mean,
        "steps": result.steps, "rhs_evaluations": result.rhs_evaluations, "setup_time_s": result.setup_time_s,
        "loop_time_s": result.loop_time_s, "stable": result.stable, "diagnosis": result.diagnosis,
        "metrics": result.metrics, "output": str(path),
    }


def _print_metrics(metrics, stream=sys.stdout):
    for m in metrics:
        ref = "" if m.get("reference") is None else f" (reference {m['reference']:.6g})"
        val = "nan" if m.get("value") is None else f"{m['value']:.6g}"
        err = "nan" if m.get("error") is None else f"{m['error']:.4g}"
        if m.get("tolerance") is None:  # a value reported without a pass/fail bar
            print(f"  ----  {m['name']:<20} value {val}{ref}  (reported)", file=stream)
            continue
        mark = "PASS" if m.get("passed") else "FAIL"
        print(f"  {mark}  {m['name']:<20} value {val}{ref}  error {err} <= {m['tolerance']:.4g}?", file=stream)


def _run_one(case, overrides, out, args):
    from .runner import simulate
    params = case.resolve(overrides)
    path = Path(out) if out else _default_out(case.name, params)
    _check_writable(path)
    scene = case.build(params)
    result = simulate(scene, case=case.name, parameters=params,
                      progress=False if (args.no_progress or args.json) else None)
    if result.stable:
        try:
            result.metrics = [m.to_dict() for m in case.score(result)]
        except Exception as err:  # a missing data set must not lose the run
            print(f"sphbench: scoring skipped: {err}", file=sys.stderr)
    result.write(path)
    status = "stable" if result.stable else f"UNSTABLE: {result.diagnosis['message']}"
    print(f"{case.name}: {result.particles} particles, {result.steps} steps, setup {result.setup_time_s:.1f} s, "
          f"loop {result.loop_time_s:.1f} s, {status}", file=sys.stderr if args.json else sys.stdout)
    if not args.json:
        _print_metrics(result.metrics)
        print(f"  result: {path}")
    return params, result, path


def cmd_run(args):
    from .cases import get_case
    case = get_case(args.case)
    overrides = _overrides(args)
    if not args.ladder:
        params, result, path = _run_one(case, overrides, args.out, args)
        if args.json:
            print(json.dumps(_summary(case.name, params, result, path), default=_json_default))
        return 0 if result.stable else EXIT_UNSTABLE
    rungs = case.ladder(args.ladder)
    outdir = Path(args.out) if args.out else Path("results") / f"{case.name}_{args.ladder}"
    summaries = []
    for rung in rungs:
        merged = {**overrides, **rung}
        params = case.resolve(merged)
        _, result, path = _run_one(case, merged, outdir / f"{case.name}_{_rung_tag(rung)}.h5", args)
        summaries.append(_summary(case.name, params, result, path))
    convergence = _ladder_orders(case, summaries)
    if args.json:
        print(json.dumps({"case": case.name, "ladder": args.ladder, "runs": summaries, "convergence": convergence},
                         default=_json_default))
    else:
        for c in convergence:
            series = ", ".join(f"{k}={v}" for k, v in c["series"].items())
            print(f"  order of {c['metric']}{' [' + series + ']' if series else ''}: {c['observed_order']:.2f} "
                  f"(expected {c['expected_order']})")
    return 0 if all(s["stable"] for s in summaries) else EXIT_UNSTABLE


def _rung_tag(rung: dict) -> str:
    """File-name tag of a ladder rung from its overrides, e.g. ``alpha45_dx0.05``."""
    parts = [f"{k}{v:g}" if isinstance(v, float) else f"{k}{v}" for k, v in sorted(rung.items())]
    return "_".join(parts).replace("/", "-") or "defaults"


def _ladder_series(summaries):
    """The runs grouped into convergence series: same parameters but for dx and dt (a ladder may hold several
    angles, scheme variants or a CFL sweep). Returns [(what distinguishes the series, its runs), ...]."""
    def key(s):
        return tuple(sorted((k, repr(v)) for k, v in s["parameters"].items() if k not in ("dx", "dt")))
    groups = {}
    for s in summaries:
        groups.setdefault(key(s), []).append(s)
    varying = {k for s in summaries for k, v in s["parameters"].items()
               if k not in ("dx", "dt") and v != summaries[0]["parameters"].get(k)}
    return [({k: runs[0]["parameters"][k] for k in sorted(varying)}, runs) for runs in groups.values()]


def _ladder_orders(case, summaries):
    """Observed order of each metric that declares one, per convergence series: a log-log fit of its error
    against dx where the metric has a reference, else the three-grid (Richardson) order of its values, with
    the extrapolated value and Roache's GCI."""
    from .scoring import grid_convergence_index, observed_order, richardson
    out = []
    for series, runs in _ladder_series(summaries):
        for spec in case.metrics:
            if spec.expected_order is None:
                continue
            rows = [(s["parameters"]["dx"], m) for s in runs for m in s["metrics"] if m["name"] == spec.name]
            entry = {"metric": spec.name, "expected_order": spec.expected_order, "series": series}
            try:
                if rows and rows[0][1].get("reference") is not None:
                    pts = [(dx, m["error"]) for dx, m in rows if m["error"] not in (None, 0)]
                    if len(pts) < 2:
                        continue
                    entry["observed_order"] = observed_order(*zip(*pts)).order
                else:
                    pts = [(dx, m["value"]) for dx, m in rows if m["value"] is not None]
                    if len(pts) < 3:
                        continue
                    est = richardson(*zip(*pts))
                    entry.update(observed_order=est.order, extrapolated=est.value,
                                 gci=grid_convergence_index(*zip(*pts)).fine)
            except ValueError as err:  # e.g. oscillatory convergence: say so instead of an order
                entry.update(observed_order=float("nan"), note=str(err))
            out.append(entry)
    return out


def _json_default(obj):
    try:
        import numpy as np
        if isinstance(obj, np.generic):
            return obj.item()
        if isinstance(obj, np.ndarray):
            return obj.tolist()
    except ImportError:
        pass
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def _read(path):
    from .result import ResultFileError, RunResult
    try:
        return RunResult.read(path)
    except ResultFileError as err:
        raise UsageError(str(err)) from None


def cmd_score(args):
    from .cases import get_case
    from .result import RunResult
    result = _read(args.file)
    metrics = [m.to_dict() for m in get_case(result.case).score(result)]
    RunResult.write_metrics(args.file, metrics)
    if args.json:
        print(json.dumps({"case": result.case, "metrics": metrics, "output": args.file}, default=_json_default))
    else:
        print(f"{result.case}: {args.file}")
        _print_metrics(metrics)
    return 0


def cmd_plot(args):
    from .plotting import plot_result
    result = _read(args.file)
    outdir = Path(args.out) if args.out else Path(args.file).with_suffix("")
    for path in plot_result(result, outdir):
        print(path)
    return 0


def cmd_export(args):
    result = _read(args.file)
    outdir = Path(args.out) if args.out else Path(args.file).with_suffix("")
    for path in result.to_csv(outdir):
        print(path)
    return 0


def cmd_list(args):
    from .cases import CASES
    for name, case in sorted(CASES.items()):
        print(f"{name:<14} {case.summary}")
    return 0


def cmd_describe(args):
    from .cases import get_case
    info = get_case(args.case).describe()
    if args.json:
        print(json.dumps(info, default=_json_default))
        return 0
    print(f"{info['name']}: {info['summary']}\nreference: {info['reference']}\nparameters:")
    for p in info["parameters"]:
        unit = f" [{p['unit']}]" if p["unit"] else ""
        print(f"  {p['name']:<20} default {p['default']!r}{unit}; {p['allowed']}; {p['doc']}")
    print("ladders:")
    for name, rungs in info["ladders"].items():
        print(f"  {name:<8} " + ", ".join(json.dumps(r) for r in rungs))
    print("metrics:")
    for m in info["metrics"]:
        order = f" (expected order {m['expected_order']})" if m["expected_order"] else ""
        print(f"  {m['name']:<20} {m['doc']}{order}")
    return 0


COMMANDS = {"list": cmd_list, "describe": cmd_describe, "run": cmd_run, "score": cmd_score, "plot": cmd_plot,
            "export": cmd_export}


def main(argv=None):
    args = build_parser().parse_args(argv)
    from .cases.base import CaseError
    from .scene import SceneError
    try:
        return COMMANDS[args.command](args)
    except (UsageError, CaseError, SceneError) as err:
        print(f"sphbench: error: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("sphbench: interrupted; finished result files are complete", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
