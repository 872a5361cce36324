"""Where a solitary wave's energy goes between the piston and the wall: the soliton case run with the energy
budget (the work of the piston, the density diffusion and the wall reflections, beside E(t) - E(0)).

    python benchmarks/soliton_energy.py [--dx DX] [--ratio A/H] [--flume-length L] [--theory first|...]
                                        [--out DIR]

A crest that falls along the flume has either lost energy (the diffusion, the only dissipation of the default
scheme, viscosity being off) or kept it in another shape (a tail shed behind a wave that is not the flume's
steady wave). The table tells the two apart: at each scored gauge's crest time after the piston has stopped, the
crest, the wave's energy (``wave_energy``) and the diffusion's work since the stop, against the wave's energy
then. A steady solitary wave's energy grows as a^(3/2) (first order), so a crest loss da/a that is
dissipation shows as an energy loss of 1.5 da/a; a crest that falls faster than its energy is reshaping (a
tail shed behind it, or the particles' own agitation), not dissipating. The kinetic share tells those two
apart: a first-order solitary wave carries half its energy as kinetic energy.

Each run is written to its own result file (atomically, with a checkpoint while it runs) and read back when
the script is run again.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from sphbench.cases import get_case
from sphbench.cases.base import G
from sphbench.cases.blocks import WATER_DENSITY
from _store import run_or_load

WALL, VISCOUS, DIFFUSION, REFLECTION = range(4)   # the energy_budget diagnostic's columns


def first_pass(case, params, result, x):
    """At gauge x, over +-3/(k c) about the target's crest time there: the highest elevation (m), and the
    pulse's width against a sech^2 of that crest and the target's k: (k c / 2) int eta dt / crest, 1 for the
    target (a steady solitary wave of a lower crest is wider by sqrt(a / crest))."""
    wave = case.wave(params)
    gauge = result.probes[f"gauge_{x:g}"]
    kc = wave.k * wave.celerity
    near = np.abs(gauge.time - case.crest_time(params, x)) <= 3.0 / kc
    eta = gauge.values[near, 0] - params["depth"]
    crest = float(np.nanmax(eta))
    return crest, 0.5 * kc * float(np.trapezoid(eta, gauge.time[near])) / crest


def wave_energy(case, params, result):
    """(t, the wave's energy E - E(0) less the reflections' work and the rest state's rise (J/m)).

    The piston pushes against the hydrostatic force rho g h^2 / 2: the work rho g h^2 X / 2 of a stroke X
    raises the still water of the shortened flume (rho g h^2 L X / (2 (L - X)) exactly) and is no wave's."""
    t = result.diagnostics["energy"].time
    energy = result.diagnostics["energy"].values[:, 3]
    work = result.diagnostics["energy_budget"].values
    piston, h, L = case.piston(params), params["depth"], params["flume_length"]
    stroke = np.asarray(piston.position(t)) - float(piston.position(0.0))
    rest_rise = WATER_DENSITY * G * h * h * L * stroke / (2.0 * (L - stroke))
    return t, energy - energy[0] - work[:, REFLECTION] - rest_rise


def first_order_energy(params) -> float:
    """The first-order solitary wave's energy (J/m): kinetic = potential = (2/3) rho g a^2 / k."""
    h, eps = params["depth"], params["amplitude_ratio"]
    return 8.0 / (3.0 * np.sqrt(3.0)) * WATER_DENSITY * G * h ** 3 * eps ** 1.5


def table(case, params, result) -> list[str]:
    t, wave = wave_energy(case, params, result)
    energy = result.diagnostics["energy"].values[:, 3]
    kinetic = result.diagnostics["energy"].values[:, 0]
    work = result.diagnostics["energy_budget"].values
    a = params["amplitude_ratio"] * params["depth"]
    stop = case.piston(params).duration
    i_stop = int(np.searchsorted(t, stop))
    e_stop = wave[i_stop]
    lines = [f"the piston stops at t = {stop:.3f} s: its work {work[i_stop, WALL]:.4g} J/m, the wave's energy "
             f"{e_stop:.4g} J/m (the first-order wave's {first_order_energy(params):.4g}), the diffusion's work "
             f"so far {work[i_stop, DIFFUSION]:.3g} J/m, the viscosity's {work[i_stop, VISCOUS]:.3g} J/m",
             "since the stop, / the wave's energy then:",
             f"{'gauge':>7} {'t (s)':>7} {'crest/a':>8} {'width':>6} {'energy':>7} {'diffusion':>10} "
             f"{'walls':>7} {'1.5 da/a':>9} {'kinetic/E':>10} {'residual/E(0)':>14}"]
    crest_stop = None
    for x in case.scored_gauges(params):
        tc = case.crest_time(params, x)
        i = min(int(np.searchsorted(t, tc)), t.size - 1)
        crest, width = first_pass(case, params, result, x)
        crest /= a
        if tc < stop:
            lines.append(f"{x:7.2f} {t[i]:7.3f} {crest:8.4f} {width:6.3f}   (the piston still moves)")
            continue
        crest_stop = crest if crest_stop is None else crest_stop
        since = (work[i] - work[i_stop]) / e_stop
        residual = energy[i] - energy[0] - work[i].sum()
        lines.append(f"{x:7.2f} {t[i]:7.3f} {crest:8.4f} {width:6.3f} {wave[i] / e_stop - 1.0:7.4f} "
                     f"{since[DIFFUSION]:10.4f} {since[WALL]:7.4f} {1.5 * (crest - crest_stop) / crest_stop:9.4f} "
                     f"{kinetic[i] / wave[i]:10.4f} {residual / energy[0]:14.2e}")
    return lines


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dx", type=float, default=0.0125)
    parser.add_argument("--ratio", type=float, default=0.75, help="a/h")
    parser.add_argument("--flume-length", type=float, default=2.5)
    parser.add_argument("--theory", default="first", help="the wave the piston generates")
    parser.add_argument("--diffusion", default="rusanov", help="the density diffusion")
    parser.add_argument("--out", default="results/soliton_energy")
    args = parser.parse_args(argv)
    case = get_case("soliton")
    params = case.resolve({"dx": args.dx, "amplitude_ratio": args.ratio, "flume_length": args.flume_length,
                           "wave_theory": args.theory, "diffusion": args.diffusion})
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    name = f"soliton_a{args.ratio:g}_dx{args.dx:g}_L{args.flume_length:g}_{args.theory}_{args.diffusion}.h5"
    result = run_or_load(case, params, out / name, energy_budget=True)
    print(f"a/h = {args.ratio:g}, dx = {args.dx:g} m ({params['depth'] / args.dx:.0f} per depth), "
          f"{args.theory} wave, {args.diffusion} diffusion: {result.particles} particles, {result.steps} steps, "
          f"{result.wall_time_s:.0f} s")
    if not result.stable:
        print(f"unstable: {result.diagnosis['message']}")
        return 1
    print("\n".join(table(case, params, result)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
