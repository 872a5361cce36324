"""Command line: ``sphbench list | describe | run | rerun | score | falsify | export | plot | sweep | stability
| report``.

Bad input exits with status 2 and one line naming the parameter and what is allowed; an unstable run exits
with status 3 after writing its result and printing its summary. With ``--strict``, a stable run whose barred
metrics (or judged convergence orders) failed exits with status 4; reported metrics never count.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path

from sphbench import __version__, api
from sphbench.api import UsageError
from sphbench.core.limits import RUN_CFL_LIMIT, STABILITY_CFL_LIMIT
from sphbench.evaluation.skill import skill_lines, skill_table
from sphbench.gpu.backend import DEVICES, cuda_module
from sphbench.user_paths import check_scheduler, os_error_line, writable_file, writable_folder

EXIT_BAD_INPUT = 2
EXIT_UNSTABLE = 3
EXIT_FAILED = 4


def _device_option(parser):
    parser.add_argument("--device", choices=DEVICES, default="cpu",
                        help="cpu (default), or cuda: the state resident on a GPU (pip install -e '.[cuda]')")


def _reference_option(parser):
    parser.add_argument("--reference", dest="references", action="append", default=[],
                        metavar="PROBE=FILE.csv[@KEY=VALUE,...]",
                        help="a measured series of a probe, in export's CSV layout, scored on the run's clock "
                             "(sphbench.evaluation.user_reference): RMS error, peak and its time, impulse, "
                             "reported unless barred; keys shift=S (s; the file's clock = the run's + S), "
                             "window=T0:T1 (s), column=LABEL, rms_bar, peak_bar, peak_time_bar, impulse_bar "
                             "(repeatable)")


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


def _ensemble(text):
    """--ensemble K: the api's own check, as argparse's one-line error."""
    try:
        value = int(text)
    except ValueError:
        value = text
    try:
        return api.check_ensemble(value)
    except UsageError as err:
        raise argparse.ArgumentTypeError(str(err)) from None


_ENSEMBLE_HELP = ("K round-off twins of each run (sphbench.run.twins: twin 0 is the plain run, twin k its particles "
                  "moved by up to 1e-9 dx, seeded with k); chaotic metrics are judged on them "
                  "(sphbench.evaluation.ensemble)")


def _cfl(text):
    value = _positive_float("--cfl")(text)
    if value > RUN_CFL_LIMIT:
        raise argparse.ArgumentTypeError(f"--cfl must be in (0, {RUN_CFL_LIMIT:g}], got {text!r}")
    return value


def _stability_high(text):
    value = _positive_float("--high")(text)
    if value > STABILITY_CFL_LIMIT:
        raise argparse.ArgumentTypeError(f"--high must be in (0, {STABILITY_CFL_LIMIT:g}], got {text!r}")
    return value


_DX_HELP = "initial particle spacing [m] (default: the case's; sphbench describe CASE)"
_CFL_HELP = "CFL number dt c0 / eps [-] (default: the case's)"
_T_END_HELP = "simulated duration [s] (default: the case's)"
_SET_HELP = "a case parameter, in the unit sphbench describe CASE gives (repeatable)"


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        sys.stderr.write(f"sphbench: error: {message}\n")
        raise SystemExit(EXIT_BAD_INPUT)


def _describe_parser(sub):
    d = sub.add_parser("describe", help="a case's parameters, ladders and metrics")
    d.add_argument("case", help="a case name (sphbench list)")
    d.add_argument("--json", action="store_true", help="print one JSON object instead")
    d.add_argument("--inputs", action="store_true",
                   help="what the case's scoring reads from a run instead: each probe's and diagnostic's "
                        "columns, units and sampling, the particle arrays, the metrics each feeds (what another "
                        "code writes for score CASE --external DIR)")
    d.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                   help="the parameters at which the bars (and, with --inputs, the inputs) are given; the bars "
                        "of some metrics depend on them (default: the case's defaults)")


def _run_parser(sub):
    r = sub.add_parser("run", help="run a case (or a ladder of resolutions) and score it")
    r.add_argument("case", nargs="?", help="the case (or given by --config)")
    r.add_argument("--config", help="a TOML file with the case, its parameters, scheme, probes and output "
                                    "(sphbench.run.config); command-line parameters override it")
    r.add_argument("--probe", dest="probes", action="append", default=[], metavar="KIND:KEY=VALUE,...",
                   help="a probe of your own, recorded and exported, not scored; x, y and size in [m]: "
                        "gauge:x=2.5, pressure:x=3.22,y=0.16,size=0.09 (on a wall), point:x=1,y=0.2 (repeatable)")
    r.add_argument("--dx", type=_positive_float("--dx"), help=_DX_HELP)
    r.add_argument("--cfl", type=_cfl, help=_CFL_HELP)
    r.add_argument("--t-end", dest="t_end", type=_positive_float("--t-end"), help=_T_END_HELP)
    r.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE", help=_SET_HELP)
    r.add_argument("--scheme", metavar="VARIANT",
                   help="a scheme variant, e.g. delta+visc or wendland+rusanov+visc=0.05 (the artificial "
                        "viscosity alpha [-]; sphbench.core.scheme); --set and --dx win over what it sets")
    r.add_argument("--ladder", help="run every rung of this ladder (ci, default, paper)")
    r.add_argument("--ensemble", type=_ensemble, metavar="K", help=_ENSEMBLE_HELP + "; each twin's file and the "
                   "summary NAME_ensemble.json go to the --out directory (default results/NAME_ensemble)")
    r.add_argument("--out", help="result file (.h5); with --ladder or --ensemble, a directory (default: results/, "
                                 "each file named by the run's non-default parameters, numbered if the name "
                                 "exists)")
    r.add_argument("--overwrite", action="store_true", help="replace an existing --out file")
    r.add_argument("--json", action="store_true", help="print one JSON summary object as the last line")
    r.add_argument("--no-progress", action="store_true", help="no progress bar (shown on a terminal)")
    r.add_argument("--strict", action="store_true",
                   help="exit with status 4 when a barred metric or a judged convergence order fails")
    _device_option(r)
    _reference_option(r)


def _rerun_parser(sub):
    q = sub.add_parser("rerun", help="repeat a run from the parameters and probes stored in its result file")
    q.add_argument("file", help="a result file (.h5)")
    q.add_argument("--out", help="result file (default: results/, named by the run's non-default parameters, "
                                 "numbered if the name exists)")
    q.add_argument("--overwrite", action="store_true", help="replace an existing --out file")
    q.add_argument("--json", action="store_true", help="print one JSON summary object as the last line")
    q.add_argument("--no-progress", action="store_true", help="no progress bar (shown on a terminal)")
    q.add_argument("--strict", action="store_true", help="exit with status 4 when a barred metric fails")


def _score_parser(sub):
    s = sub.add_parser("score", help="score a result file, or another code's runs (--external), against the "
                                     "case's reference",
                       description="sphbench score FILE.h5 scores a sphbench result file (and stores the metrics "
                                   "in it); sphbench score CASE --external DIR [DIR ...] scores runs of any code, "
                                   "each a folder of CSV files and a manifest.toml (sphbench.workflow.external; sphbench "
                                   "describe CASE --inputs lists what to write), with the same scoring and "
                                   "verdicts; several folders are a ladder and get observed orders.")
    s.add_argument("file", metavar="FILE|CASE", help="a result file (.h5); with --external, the case the folders "
                                                    "were run for")
    s.add_argument("--external", nargs="+", metavar="DIR", help="folders of external runs of CASE (several: a "
                                                                "ladder, scored with observed orders)")
    _reference_option(s)
    s.add_argument("--json", action="store_true", help="print one JSON object instead")
    s.add_argument("--strict", action="store_true", help="exit with status 4 when a barred metric (or, for a "
                                                         "ladder, a judged order) fails")


def _falsify_parser(sub):
    f = sub.add_parser("falsify", help="score null predictions (zero, flat, delayed, scaled) to show that "
                                       "the case's bars discriminate")
    f.add_argument("case", help="a case name (sphbench list)")
    f.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE", help=_SET_HELP)
    f.add_argument("--dx", type=_positive_float("--dx"), help=_DX_HELP)
    f.add_argument("--cfl", type=_cfl, help=_CFL_HELP)
    f.add_argument("--t-end", dest="t_end", type=_positive_float("--t-end"), help=_T_END_HELP)
    f.add_argument("--json", action="store_true", help="print one JSON object instead")


def _result_file_parser(sub, name, help):
    """A command that reads a result file and writes beside it (export, plot): its FILE and --out."""
    parser = sub.add_parser(name, help=help)
    parser.add_argument("file", help="a result file (.h5)")
    parser.add_argument("--out", help="output directory (default: beside the file)")
    return parser


def _export_parser(sub):
    e = _result_file_parser(sub, "export", "CSV files of a result's probes and diagnostics")
    e.add_argument("--xdmf", action="store_true", help="also write FILE.xdmf beside the result: its snapshots "
                                                       "as a time series of points for ParaView or VisIt")
    e.add_argument("--external", metavar="DIR", help="instead of the CSV export, write DIR as an external run's "
                                                     "folder (manifest.toml and the files the case's scoring "
                                                     "reads, sphbench.workflow.external): score CASE --external DIR "
                                                     "scores it")
    e.add_argument("--overwrite", action="store_true", help="with --external: also replace another result's "
                                                            "export in DIR (another code's files never)")


def _plot_parser(sub):
    p = _result_file_parser(sub, "plot", "PNG plots of a result file")
    p.add_argument("--animate", action="store_true", help="also an animation of the snapshots (MP4 with ffmpeg, "
                                                          "else GIF)")
    p.add_argument("--colour", default="pressure", choices=("pressure", "phase", "speed"),
                   help="what colours the particles in the animation (default pressure)")
    p.add_argument("--format", choices=("mp4", "gif"), help="the animation's format (default: mp4 where ffmpeg "
                                                           "is found, else gif)")
    p.add_argument("--fps", type=_positive_float("--fps"), default=10.0,
                   help="animation frames per second [1/s] (default 10)")


def _acoustic_parser(sub):
    a = sub.add_parser("acoustic", help="whether wall-pressure peaks are the model's acoustics or the flow's: "
                                        "two results of one set-up at two sound speeds")
    a.add_argument("files", nargs=2, metavar="FILE", help="two result files (.h5) that differ only in sound speed "
                                                         "(--set sound_speed_factor=..., or c0 for the jet)")
    a.add_argument("--probe", dest="probes", action="append", default=[], metavar="NAME",
                   help="a wall-pressure probe (default: every wall sensor of the results)")
    a.add_argument("--window", nargs=2, type=float, metavar=("T0", "T1"),
                   help="look for the peak in T0 <= t <= T1 [s] (default: the whole run)")
    a.add_argument("--json", action="store_true", help="print one JSON object instead")


def _sweep_parser(sub):
    w = sub.add_parser("sweep", help="runs of ladder x scheme variants x parameters into a results store")
    w.add_argument("case", help="a case name (sphbench list)")
    w.add_argument("--ladder", default="ci", help="ci, default or paper (default: ci); none: no ladder, "
                                                  "--param dx=... gives the resolutions")
    w.add_argument("--schemes", nargs="+", default=[], metavar="VARIANT",
                   help="scheme variants, e.g. rusanov delta+visc wendland+rusanov (see sphbench.core.scheme)")
    w.add_argument("--param", dest="params", action="append", default=[], metavar="KEY=V1,V2",
                   help="a case parameter's values, in its unit (sphbench describe CASE; repeatable; the cross "
                        "product is run)")
    w.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                   help="a parameter every run shares, in its unit (a rung's own value wins)")
    w.add_argument("--cfl", type=_cfl, help=_CFL_HELP)
    w.add_argument("--t-end", dest="t_end", type=_positive_float("--t-end"), help=_T_END_HELP)
    w.set_defaults(dx=None)
    w.add_argument("--ensemble", type=_ensemble, metavar="K", help=_ENSEMBLE_HELP + "; a report shows their spread")
    w.add_argument("--rungs", type=int, help="only the ladder's first N rungs (e.g. to leave out an "
                                             "unaffordable finest one)")
    w.add_argument("--jobs", type=int, default=1, help="local worker processes (default 1)")
    w.add_argument("--scheduler", help="address of a Dask distributed scheduler (tcp://host:8786)")
    w.add_argument("--results", default="results/store", help="results store (default results/store)")
    w.add_argument("--dry-run", action="store_true", help="list the runs and which are done, run nothing")
    _device_option(w)


def _stability_parser(sub):
    t = sub.add_parser("stability", help="largest stable CFL of a case and scheme, by bisection")
    t.add_argument("case", help="a case name (sphbench list)")
    t.add_argument("--dx", type=_positive_float("--dx"), help=_DX_HELP)
    t.add_argument("--t-end", dest="t_end", type=_positive_float("--t-end"),
                   help="simulated duration [s] of each trial run; a short one suffices: a too-large time step "
                        "blows up within tens of steps")
    t.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE", help=_SET_HELP)
    t.set_defaults(cfl=None)
    t.add_argument("--schemes", nargs="+", default=[""], metavar="VARIANT",
                   help="scheme variants, each bisected on its own (default: the case's scheme)")
    t.add_argument("--low", type=_positive_float("--low"), default=0.25,
                   help="the bracket's bottom, a CFL number [-] taken to be stable (default 0.25)")
    t.add_argument("--high", type=_stability_high, default=STABILITY_CFL_LIMIT,
                   help=f"the bracket's top, a CFL number [-] (default and at most {STABILITY_CFL_LIMIT:g}, past "
                        f"RK4's 2 sqrt(2); "
                        f"runs other than stability runs stop at CFL {RUN_CFL_LIMIT:g})")
    t.add_argument("--tolerance", type=_positive_float("--tolerance"), default=0.05,
                   help="the bisection stops when the bracket is this narrow, in CFL number [-] (default 0.05)")
    t.add_argument("--results", default="results/store", help="results store the limit is saved in (default "
                                                              "results/store)")
    _device_option(t)


def _report_parser(sub):
    o = sub.add_parser("report", help="tables, convergence and work-precision plots of a results store")
    o.add_argument("--results", default="results/store", help="results store (default results/store)")
    o.add_argument("--out", help="the report's folder (default results/report; the package's own docs/results "
                                 "only with --publish)")
    o.add_argument("--publish", action="store_true", help="write the published report, docs/results")
    o.add_argument("--from-pieces", action="store_true",
                   help="no store: re-render the folder's case pages from their own tables and its index from "
                        "the pieces (<case>.json) already there")
    o.add_argument("--cases", nargs="+", help="only these cases")
    o.add_argument("--note", default="", help="a paragraph for the index (e.g. how the sweeps were run)")
    o.add_argument("--external", nargs="+", default=[], metavar="DIR",
                   help="other codes' runs (score CASE --external DIR's folders) beside the store's: one line per "
                        "code and hardware in the error plots, and a table of them")


def build_parser():
    parser = _Parser(prog="sphbench", description="Validation benchmarks for 2D SPH of violent wave impacts")
    parser.add_argument("--version", action="version", version=f"sphbench {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    sub.add_parser("list", help="list the cases")
    _describe_parser(sub)
    _run_parser(sub)
    _rerun_parser(sub)
    _score_parser(sub)
    _falsify_parser(sub)
    _export_parser(sub)
    _plot_parser(sub)
    _acoustic_parser(sub)
    _sweep_parser(sub)
    _stability_parser(sub)
    _report_parser(sub)
    return parser


def _overrides(args):
    overrides = {}
    for item in args.sets:
        if "=" not in item:
            raise UsageError(f"--set expects KEY=VALUE, got {item!r}")
        key, value = item.split("=", 1)
        overrides[key.strip()] = value.strip()
    for key in ("dx", "cfl", "t_end"):
        if getattr(args, key, None) is not None:
            if key in overrides:
                raise UsageError(f"--set {key}={overrides[key]} and --{key.replace('_', '-')} both give {key}; "
                                 "give one of them")
            overrides[key] = getattr(args, key)
    return overrides


def _print_metrics(metrics, stream=None):
    stream = stream or sys.stdout   # at call time: a captured or redirected stdout
    from sphbench.evaluation.scoring import metric_verdict
    for m in metrics:
        unit = f" {m['unit']}" if m.get("unit") else ""
        # an error metric's reference is 0 by construction (its value is the error): nothing to show
        zero_by_construction = m.get("reference") == 0 and m.get("value") is not None and \
            m.get("error") is not None and abs(m["value"]) == m["error"]
        ref = "" if m.get("reference") is None or zero_by_construction else \
            f" (reference {m['reference']:.6g}{unit})"
        val = "nan" if m.get("value") is None else f"{m['value']:.6g}{unit}"
        err = "nan" if m.get("error") is None else f"{m['error']:.4g}"
        verdict = metric_verdict(m)
        if verdict == "reported":   # a value without a pass/fail bar: its source says why
            why = m.get("description", "") if m.get("description", "").startswith("not scored") else ""
            print(f"  reported  {m['name']:<22} value {val}{ref}{'  ' + why if why else ''}", file=stream)
            continue
        print(f"  {verdict.upper():<8}  {m['name']:<22} value {val}{ref}  error {err} <= {m['tolerance']:.4g}?",
              file=stream)


def _verdict_counts(metrics) -> str:
    """Counts of the verdicts; "indeterminate" (a chaotic metric's one run, an ensemble straddling its bar)
    only where there is one."""
    from sphbench.evaluation.scoring import metric_verdict
    verdicts = [m["verdict"] if "twins" in m else metric_verdict(m) for m in metrics]   # judgements as they are
    open_ = verdicts.count("indeterminate")
    return (f"{verdicts.count('pass')} passed, {verdicts.count('fail')} failed, "
            + (f"{open_} indeterminate, " if open_ else "") + f"{verdicts.count('reported')} reported")


def _any_failed(metrics) -> bool:
    from sphbench.evaluation.scoring import metric_verdict
    return any(metric_verdict(m) == "fail" for m in metrics)


def _failed_hint(case_name, failed, args) -> None:
    """After failed bars without --strict: where the bars come from, and how to make them the exit status."""
    if failed and not args.strict:
        print(f"  a bar failed: sphbench describe {case_name} gives each bar's source; --strict makes a failed "
              f"bar exit with status {EXIT_FAILED}", file=sys.stderr if args.json else sys.stdout)


def _print_orders(convergence, stream=None):
    stream = stream or sys.stdout
    for c in convergence:
        series = ", ".join(f"{k}={v}" for k, v in c["series"].items())
        order = c.get("observed_order")
        shown = "n/a" if order is None or order != order else f"{order:.2f}"
        if c["expected_order"] is None:
            judged = f"reported ({c.get('order_source', 'no order expected')})"
        else:
            band = "" if c["band"] is None else f" +- {c['band']:.2g}"
            judged = f"{c['verdict'].upper()} (expected {c['expected_order']:g}{band})"
        note = f"; {c['note']}" if c.get("note") else ""
        print(f"  order of {c['metric']}{' [' + series + ']' if series else ''}: {shown}  {judged}{note}",
              file=stream)


def _print_run(run, args):
    """One run's status line (stderr with --json), then its verdicts and where it was written."""
    result = run.result
    if run.scoring_error:
        print(f"sphbench: scoring skipped: {run.scoring_error}", file=sys.stderr)
    status = "stable" if result.stable else f"UNSTABLE: {result.diagnosis['message']}"
    resumed = result.solver.get("resumed_at")
    resumed = "" if resumed is None else f", resumed from its checkpoint at t = {resumed:.6g} s"
    print(f"{run.case}: {result.particles} particles, {result.steps} steps, setup {result.setup_time_s:.1f} s, "
          f"compile {result.compile_time_s:.1f} s, loop {result.loop_time_s:.1f} s{resumed}, {status}",
          file=sys.stderr if args.json else sys.stdout)
    if not args.json:
        _print_metrics(result.metrics)
        if result.metrics:
            print(f"  verdicts: {_verdict_counts(result.metrics)}")
        print(f"  result: {run.path}" + (f" (snapshots for ParaView: {run.xdmf})" if run.xdmf else ""))


def _progress(args):
    return False if (args.no_progress or args.json) else None


def _from_config(args):
    """(case name, overrides) from --config, --scheme and the command line (the command line wins)."""
    scheme = getattr(args, "scheme", None)
    cli = {**api.overrides_with_scheme({}, scheme), **_overrides(args)}
    from sphbench.evaluation.user_reference import merged, parse_reference
    args.references = [parse_reference(text) for text in args.references]
    if not args.config:
        if not args.case:
            raise UsageError("run: give a case (sphbench list) or --config FILE.toml")
        args.references = merged((), args.references)
        return args.case, cli
    from sphbench.run.config import ConfigError, load_run_config
    try:
        config = load_run_config(args.config)
    except ConfigError as err:
        raise UsageError(str(err)) from None
    if args.case and args.case != config.case:
        raise UsageError(f"run: the case {args.case!r} differs from {config.case!r} in --config {args.config}")
    args.probes = config.probes + args.probes
    args.references = merged(config.references, args.references)   # the command line's over the file's
    if args.out is None:
        args.out = config.out
    return config.case, {**config.parameters, **cli}


def cmd_run(args):
    name, overrides = _from_config(args)
    case = api.get_case(name)
    if args.ensemble is not None:
        return _run_ensemble(case, overrides, args)
    if not args.ladder:
        run = api.run_case(case, overrides, probes=args.probes, out=args.out, overwrite=args.overwrite,
                           progress=_progress(args), device=args.device, references=args.references)
        return _after_single_run(run, args)
    ladder = api.run_ladder(case, args.ladder, overrides, probes=args.probes, out=args.out,
                            progress=_progress(args), device=args.device, each=lambda run: _print_run(run, args),
                            references=args.references)
    if args.json:
        print(json.dumps({"case": case.name, "ladder": args.ladder, "runs": ladder.summaries,
                          "convergence": ladder.convergence}, default=_json_default))
    else:
        _print_orders(ladder.convergence)
    if not ladder.stable:
        return EXIT_UNSTABLE
    _failed_hint(case.name, ladder.failed, args)
    return EXIT_FAILED if args.strict and ladder.failed else 0


def _run_ensemble(case, overrides, args):
    """``run CASE --ensemble K``: each twin as a run is printed, then each metric judged over the twins."""
    if args.ladder:
        raise UsageError("--ensemble: twins of one run; give --ladder or --ensemble, not both")
    if args.overwrite:
        raise UsageError("--overwrite: an ensemble's twins are numbered, never overwritten; leave it out")
    ensemble = api.run_ensemble(case, overrides, args.ensemble, probes=args.probes, out=args.out,
                                progress=_progress(args), device=args.device, references=args.references,
                                each=lambda run: _print_run(run, args))
    if args.json:
        print(json.dumps(ensemble.summary(), default=_json_default))
    else:
        _print_judgements(ensemble.judgements)
        print(f"  ensemble verdicts: {_verdict_counts(ensemble.judgements)}")
        print(f"  summary: {ensemble.path}")
    if not ensemble.stable:
        return EXIT_UNSTABLE
    _failed_hint(case.name, ensemble.failed, args)
    return EXIT_FAILED if args.strict and ensemble.failed else 0


def _print_judgements(judgements, stream=None):
    """Each barred metric's median error over the twins, its bootstrap interval and the ensemble's verdict."""
    stream = stream or sys.stdout
    if judgements:
        twins = judgements[0]["twins"]
        print(f"ensemble of {twins} twins: median error [{judgements[0]['confidence']:.0%} bootstrap interval] "
              "against the bar", file=stream)
    for j in judgements:
        if j["tolerance"] is None:
            continue

        def num(x):
            return "nan" if x is None else f"{x:.4g}"
        low, high = j["interval"]
        flag = "  (chaotic)" if j.get("chaotic") else ""
        print(f"  {j['verdict'].upper():<13} {j['name']:<22} median {num(j['median_error'])} [{num(low)}, "
              f"{num(high)}] <= {j['tolerance']:.4g}?{flag}", file=stream)


def cmd_rerun(args):
    """Repeat a run: the case, parameters and user probes stored in its result file."""
    run = api.rerun(args.file, out=args.out, overwrite=args.overwrite, progress=_progress(args))
    return _after_single_run(run, args)


def _after_single_run(run, args):
    """A run's report, its JSON summary with --json, and the exit status of its stability and verdicts."""
    _print_run(run, args)
    if args.json:
        print(json.dumps(run.summary(), default=_json_default))
    if not run.stable:
        return EXIT_UNSTABLE
    _failed_hint(run.case, run.failed, args)
    return EXIT_FAILED if args.strict and run.failed else 0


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


def cmd_score(args):
    if args.external and args.references:
        raise UsageError("--reference: scores a result file's probe (score FILE.h5 --reference ...), not --external")
    if args.external:
        return _score_external(args)
    writable_file("score", args.file)   # the metrics are stored in the file
    run = api.score_result(args.file, references=args.references)
    if args.json:
        print(json.dumps({"case": run.case, "metrics": run.metrics, "output": args.file}, default=_json_default))
    else:
        print(f"{run.case}: {args.file}")
        _print_metrics(run.metrics)
        print(f"  verdicts: {_verdict_counts(run.metrics)}")
    _failed_hint(run.case, run.failed, args)
    return EXIT_FAILED if args.strict and run.failed else 0


def _score_external(args):
    """``score CASE --external DIR [DIR ...]``: other codes' runs, scored as a result file is; a ladder with
    observed orders when several folders are given."""
    scored = api.score_external(args.file, args.external)
    summaries, convergence = scored.summaries, scored.convergence
    if args.json:
        if len(summaries) == 1:
            s = summaries[0]
            print(json.dumps({"case": scored.case, "metrics": s["metrics"], "output": s["output"],
                              "external": s["external"]}, default=_json_default))
        else:
            print(json.dumps({"case": scored.case, "runs": summaries, "convergence": convergence},
                             default=_json_default))
    else:
        for run, s in zip(scored.runs, summaries):
            print(f"{scored.case}: {run.folder} ({run.manifest.label}, dx {s['parameters']['dx']:g} m, "
                  f"{s['particles']} particles, {s['wall_time_s']:.1f} s)")
            _print_metrics(s["metrics"], stream=sys.stdout)
            print(f"  verdicts: {_verdict_counts(s['metrics'])}")
        _print_orders(convergence, stream=sys.stdout)
    _failed_hint(scored.case, scored.failed, args)
    return EXIT_FAILED if args.strict and scored.failed else 0


def cmd_falsify(args):
    from sphbench.evaluation.falsify import MIN_NULLS, coverage, falsify
    case = api.get_case(args.case)
    overrides = _overrides(args)
    runs = [overrides] if overrides else case.falsification_parameters()
    out = []
    for rung in runs:
        params = case.resolve(rung)
        rows = falsify(case, rung)
        counts = coverage(case, rows, params)
        out.append({"parameters": rung, "rows": rows, "coverage": counts})
        if not args.json:
            print(f"{case.name} {json.dumps(rung)}:")
            for r in rows:
                mark = "ok " if r["ok"] else "BAD"
                err = "nan" if r["error"] != r["error"] else f"{r['error']:.4g}"
                print(f"  {mark} {r['prediction']:<28} {r['metric']:<24} {r['verdict']:<8} (expected "
                      f"{r['expect']}) error {err} bar {r['tolerance']}")
            for name, n in counts.items():
                if n < MIN_NULLS:
                    print(f"  BAD {name}: failed by {n} null predictions, fewer than {MIN_NULLS}")
    if args.json:
        print(json.dumps({"case": case.name, "runs": out}, default=_json_default))
    bad = any(not r["ok"] for run in out for r in run["rows"]) or \
        any(n < MIN_NULLS for run in out for n in run["coverage"].values())
    return EXIT_FAILED if bad else 0


def cmd_acoustic(args):
    from sphbench.evaluation.acoustic import compare_sound_speeds
    a, b = (api.read_result(path) for path in args.files)
    try:
        rows = compare_sound_speeds(a, b, args.probes, args.window)
    except ValueError as err:
        raise UsageError(str(err)) from None
    if args.json:
        print(json.dumps({"case": a.case, "files": args.files, "probes": rows}, default=_json_default))
        return 0
    print(f"{a.case}: peaks at c0 = {rows[0]['c0'][0]:g} and {rows[0]['c0'][1]:g} m/s")
    for r in rows:
        print(f"  {r['probe']:<16} {r['peak'][0]:.4g} Pa at {r['peak_time'][0]:.4f} s, {r['peak'][1]:.4g} Pa at "
              f"{r['peak_time'][1]:.4f} s: {100 * r['acoustic_share']:.0f} % scales with c0 (a water hammer "
              f"rho0 c0 U with U = {r['implied_speed']:.3g} m/s): {r['verdict']}")
    return 0


def cmd_plot(args):
    from sphbench.campaign.plotting import plot_result
    result = api.read_result(args.file)
    if args.animate:
        if not result.snapshots:
            raise UsageError(f"--animate: {args.file} has no snapshots (run with --set snapshots=N, N >= 2)")
        from sphbench.campaign.animation import writer_kind
        try:
            args.format = writer_kind(args.format)
        except ValueError as err:
            raise UsageError(str(err)) from None
    outdir = _output_folder(args)
    for path in plot_result(result, outdir):
        print(path)
    if args.animate:
        from sphbench.campaign.animation import animate_result
        try:
            print(animate_result(result, outdir / f"{result.case}_animation", colour=args.colour, fps=args.fps,
                                 kind=args.format))
        except ValueError as err:
            raise UsageError(str(err)) from None
    return 0


def _output_folder(args) -> Path:
    """plot's and export's folder: --out, or the result's name without its suffix (checked writable)."""
    if args.out:
        return writable_folder("--out", args.out)
    outdir = Path(args.file).with_suffix("")
    if outdir == Path(args.file):
        raise UsageError(f"{args.file} has no suffix such as .h5, so its default output folder would be the "
                         "file itself; give --out DIR")
    return writable_folder("--out (default: beside the file)", outdir)


def cmd_export(args):
    result = api.read_result(args.file)
    if args.xdmf:   # written beside the result
        writable_folder("--xdmf", Path(args.file).parent)
    if args.external:
        writable_folder("--external", args.external)
        from sphbench.workflow.external import export_external
        try:
            paths = export_external(result, args.external, overwrite=args.overwrite)
        except ValueError as err:
            raise UsageError(f"{args.file}: {err}") from None
    else:
        outdir = _output_folder(args)
        paths = result.to_csv(outdir)
        from sphbench.evaluation.user_reference import export as export_references
        paths += export_references(result, outdir, taken=paths)   # the user references' scores
    for path in paths:
        print(path)
    if args.xdmf:
        from sphbench.run.result import ResultFileError
        from sphbench.run.xdmf import write_xdmf
        try:
            print(write_xdmf(args.file))
        except ResultFileError as err:
            raise UsageError(str(err)) from None
    return 0


def cmd_list(args):
    for name, summary in api.list_cases().items():
        print(f"{name:<14} {summary}")
    return 0


def _describe_inputs(case, args):
    """``describe CASE --inputs``: what a run must provide for the case's scoring."""
    overrides = _overrides(args)
    params = case.resolve(overrides)
    specs = api.case_inputs(case, overrides)
    if args.json:
        print(json.dumps({"case": case.name, "parameters": overrides, "inputs": [s.describe() for s in specs]},
                         default=_json_default))
        return 0
    from sphbench.workflow.external import DIAGNOSTICS, FINAL_STATE, MANIFEST, POINTS_SUFFIX, SNAPSHOTS
    barred = set(case.barred(params))
    shown = json.dumps(overrides) if overrides else "the defaults"
    print(f"{case.name}: what the scoring reads from a run (parameters: {shown}); another code writes it as "
          f"a folder with {MANIFEST} for sphbench score {case.name} --external DIR")
    for spec in specs:
        if spec.kind == "final_state":
            where = FINAL_STATE
        elif spec.kind == "snapshots":
            where = f"{SNAPSHOTS}/NNN.csv, each with '# time_s: T'"
        else:
            where = f"{spec.name}.csv" + (f" (or columns of {DIAGNOSTICS})" if spec.kind == "diagnostic" else "")
            if spec.points:
                where += f" and {spec.name}{POINTS_SUFFIX}"
        title = spec.kind.replace("_", " ") + ("" if spec.kind in ("final_state", "snapshots") else f" {spec.name}")
        print(f"  {title}{' (optional)' if spec.optional else ''}: {where}")
        cols = ", ".join(f"{c.name} [{c.unit}]" if c.unit else c.name for c in spec.columns if c.required)
        extra = ", ".join(f"{c.name} [{c.unit}]" if c.unit else c.name for c in spec.columns if not c.required)
        first = "time_s, " if spec.kind in ("probe", "diagnostic") else ""
        if spec.points:
            cols = f"one column per sensor point, each [{spec.columns[0].unit}]"
        print(f"      columns: {first}{cols}" + (f"; optional: {extra}" if extra else ""))
        if spec.doc:
            print(f"      what: {spec.doc}")
        if spec.sampling:
            print(f"      sampling: {spec.sampling}")
        start, end = spec.span or (None, None)
        checked = ([f"a typical interval of {spec.every:g} s at most"] if spec.every is not None else []) + \
            ([f"samples from {start:g} s"] if start is not None else []) + \
            ([f"samples up to {end:g} s"] if end is not None else [])
        if checked:   # what score --external checks (else: not scored, with the reason)
            print("      checked: " + "; ".join(checked))
        print("      feeds: " + ", ".join(f"{m} (barred)" if m in barred else m for m in spec.metrics))
    return 0


def cmd_describe(args):
    case = api.get_case(args.case)
    if args.inputs:
        return _describe_inputs(case, args)
    overrides = _overrides(args)
    info = api.describe_case(case, overrides)
    if args.json:
        table = skill_table(case, overrides)
        info["skill"] = None if table is None else table.to_dict()
        print(json.dumps(info, default=_json_default))
        return 0
    print(f"{info['name']}: {info['summary']}\nreference: {info['reference']}\nparameters:")
    for p in info["parameters"]:
        unit = f" [{p['unit']}]" if p["unit"] else ""
        print(f"  {p['name']:<20} default {p['default']!r}{unit}; {p['allowed']}; {p['doc']}")
    print("ladders:")
    for name, rungs in info["ladders"].items():
        print(f"  {name:<8} " + ", ".join(json.dumps(r) for r in rungs))
    where = ", ".join(f"{k}={v}" for k, v in overrides.items()) if overrides else "the defaults"
    print(f"metrics (bars at {where}):")
    for m in info["metrics"]:
        tol = m["tolerance"]
        bar = "reported" if tol is None else f"bar {tol:g}"
        if m["composite"]:   # a function of the parameters: its value here, and that it changes
            bar += f" (at {where}; it depends on the parameters)"
        print(f"  {m['name']:<24} {m['doc']}")
        print(f"  {'':<24} {bar}: {m['source']}")
        if m["expected_order"] is not None:
            print(f"  {'':<24} expected order {m['expected_order']:g} (two-sided band 2 s / sqrt(sum (ln dx - "
                  f"mean)^2), s = {m['order_scatter']:g}, on errors that fall): {m['order_source']}")
        if m["extrapolated_bar"] is not None:
            bar = m["extrapolated_bar"]
            shown = f"{bar:g}" if isinstance(bar, float) else bar
            print(f"  {'':<24} error extrapolated to dx -> 0 within {shown}: {m['extrapolated_source']}")
        if m["expected_order"] is None and m["order_source"]:
            print(f"  {'':<24} order: {m['order_source']}")
        if m.get("chaotic"):   # one run gets no verdict: run --ensemble K
            print(f"  {'':<24} chaotic, judged on an ensemble (run --ensemble K): {m['chaotic_source']}")
    for line in skill_lines(case, overrides):   # does each score rank? (cases with independent predictions)
        print(line)
    return 0


def cmd_sweep(args):
    if args.jobs < 1:   # before planning: nothing of a bad sweep runs
        raise UsageError(f"--jobs must be an integer >= 1, got {args.jobs}")
    if Path(args.results).exists() and not Path(args.results).is_dir():
        raise UsageError(f"--results: {args.results} is a file; expected a results store folder")
    if not args.dry_run:   # before the first run, not after it
        writable_folder("--results", args.results)
        if args.scheduler:
            check_scheduler(args.scheduler)
    if args.dry_run:
        jobs = api.plan_sweep(args.case, ladder=args.ladder, schemes=args.schemes, params=args.params,
                              fixed=_overrides(args), rungs=args.rungs, results=args.results, device=args.device,
                              ensemble=args.ensemble)
        from sphbench.campaign.store import ResultStore
        for job in jobs:   # done: verified by its checksum (campaign.store)
            print(f"{ResultStore.status(job.path)[0]:<7}  {job.path}  {job.overrides}")
        return 0
    summary = api.sweep(args.case, ladder=args.ladder, schemes=args.schemes, params=args.params,
                        fixed=_overrides(args), rungs=args.rungs, results=args.results, jobs=args.jobs,
                        scheduler=args.scheduler, device=args.device, ensemble=args.ensemble)
    print(f"{summary['ran']} runs in {summary['wall_time_s'] / 60:.1f} min; store: {args.results}")
    for group in summary.get("ensembles", []):
        print(f"{args.case} {group['label']}:")
        _print_judgements(group["metrics"])
    return 0


def cmd_stability(args):
    from sphbench.campaign.stability import largest_stable_cfl, save_limit
    from sphbench.core.scheme import Scheme
    case = api.get_case(args.case)
    base = _overrides(args)
    if not args.low < args.high:
        raise UsageError(f"--low must be below --high, got {args.low:g} >= {args.high:g}")
    writable_folder("--results", args.results)
    if args.device == "cuda":
        cuda_module()   # no device: say so before the first run
    for variant in args.schemes:
        overrides = {**base, **(Scheme.variant_overrides(variant) if variant else {})}
        case.resolve(overrides)   # bad input fails before the first run
        print(f"{case.name} {overrides}:")
        limit = largest_stable_cfl(case, overrides, low=args.low, high=args.high, tolerance=args.tolerance,
                                   device=args.device, log=print)
        path = save_limit(args.results, limit)
        print(f"  largest stable CFL {limit.low:.4g}, first unstable {limit.high:.4g}  ({path})")
    return 0


def cmd_report(args):
    from sphbench.campaign.report import build_report
    from sphbench.campaign.store import ResultStore
    from sphbench.campaign.stability import load_limits
    from sphbench.workflow.external import ExternalInputError
    from sphbench.campaign.report import ReportFolderError, reassemble, report_folder
    from sphbench.run.result import ResultFileError
    from sphbench.run.schema import StoreFileError
    try:
        out = writable_folder("--out", report_folder(args.out, args.publish))   # before the pages are built
        if args.from_pieces:
            print(reassemble(out))
            return 0
    except ReportFolderError as err:
        raise UsageError(str(err)) from None
    try:
        # a store of stability limits alone (what `sphbench stability --results` writes) is a report too
        if not ResultStore(args.results).cases() and not load_limits(args.results) and not args.external:
            raise UsageError(f"--results: no runs and no stability limits in {args.results}")
        print(build_report(args.results, out, cases=args.cases, note=args.note, external=args.external))
    # a run the store's index lists but cannot be read whole; FileExistsError: a file where a piece would go
    except (ExternalInputError, StoreFileError, ResultFileError, FileExistsError) as err:
        raise UsageError(str(err)) from None
    return 0


COMMANDS = {"list": cmd_list, "describe": cmd_describe, "run": cmd_run, "rerun": cmd_rerun, "score": cmd_score,
            "falsify": cmd_falsify, "acoustic": cmd_acoustic, "plot": cmd_plot,
            "export": cmd_export, "sweep": cmd_sweep, "stability": cmd_stability, "report": cmd_report}


def main(argv=None):
    args = build_parser().parse_args(argv)
    from sphbench.run.interrupt import Interrupted
    try:
        return COMMANDS[args.command](args)
    except api.input_errors() as err:
        print(f"sphbench: error: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Interrupted as err:   # the time loop stopped after a whole step and kept it in its checkpoint
        print(f"sphbench: {err}", file=sys.stderr)
        return err.exit_status
    except BrokenPipeError:   # the reader of stdout left (| head): nothing more to say to it
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    except OSError as err:   # a user's path that cannot be read or written: one line naming it
        print(f"sphbench: error: {os_error_line(err)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except (KeyboardInterrupt, SystemError) as err:
        from sphbench.run.interrupt import Terminated
        cause = err   # a signal's exception raised inside compiled calls comes back wrapped in one per call
        while isinstance(cause, SystemError) and (cause.__cause__ or cause.__context__) is not None:
            cause = cause.__cause__ or cause.__context__
        if isinstance(cause, Terminated):   # SIGTERM outside the time loop: exit 143, cleaned up
            raise cause from None
        if isinstance(err, SystemError) and not isinstance(cause, KeyboardInterrupt):
            raise   # a real SystemError is a bug: keep its traceback
        print("sphbench: interrupted; finished result files are complete", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
