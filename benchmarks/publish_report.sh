#!/usr/bin/env bash
# Regenerate the published report (docs/results) from a results store: the stability map of the stiff cases,
# the default ladders of the cases that a 2-core workstation runs in about an hour, the ci ladders of the
# two-phase cases, the beach at the resolutions it affords, then the report. Runs already in the store are skipped, so this script resumes where it
# was stopped; each part's wall time goes into the index.
#   benchmarks/publish_report.sh [STORE]        (default results/store)
# SPHBENCH_JOBS: worker processes per sweep (default 1); SPHBENCH_REPORT_NOTE: a paragraph for the index.
# A run stored unscored (or scored with older bars) is rescored with `sphbench score FILE`.
set -euo pipefail
store="${1:-results/store}"
jobs="${SPHBENCH_JOBS:-1}"
costs=""

part() {   # part LABEL COMMAND...: run one piece, record its wall time
    local label="$1" start=$SECONDS
    shift
    echo "== $label"
    "$@"
    local took=$((SECONDS - start))
    echo "== $label: ${took} s"
    costs="${costs}${costs:+; }${label} $((took / 60)) min $((took % 60)) s"
}

# stability map: largest stable CFL up to 2.9 (past RK4's 2 sqrt(2)), short runs (a too-large step blows up
# within tens of steps) except the beach, whose stiffest moment is its impact at the end of the run; every
# single-phase configuration with six variants: Rusanov and delta-SPH, each with and without viscosity, and
# each with the Wendland kernel (references/linear_stability.py predicts 1.06 and 2.64 for the last two)
six_variants="rusanov rusanov+visc delta delta+visc rusanov+wendland delta+wendland"
part "stability jet 80 deg" sphbench stability jet --set alpha=80 --set c0=900 --dx 0.1 --t-end 0.05 \
    --results "$store" --schemes $six_variants
part "stability soliton a/h 0.75" sphbench stability soliton --set amplitude_ratio=0.75 --dx 0.0125 \
    --t-end 0.5 --results "$store" --schemes $six_variants
part "stability hydrostatic" sphbench stability hydrostatic --dx 0.05 --t-end 0.3 --results "$store" \
    --schemes $six_variants
part "stability hydrostatic2 at density ratio 1000" sphbench stability hydrostatic2 --dx 0.1 --t-end 0.3 \
    --set air_density=1.0 --results "$store" --schemes rusanov delta chen   # the tank refuses cohesion
part "stability dambreak2 at density ratio 1000" sphbench stability dambreak2 --dx 0.06 --t-end 0.3 \
    --results "$store" --schemes rusanov delta cohesion chen
# the beach's bracket starts at 0.5: a probe at 0.25 runs 16 000 steps to the impact (12 min here)
part "stability beach impact" sphbench stability beach --dx 0.05 --low 0.5 --results "$store" \
    --schemes $six_variants

# default ladders (the soliton's default ladder, 20 000 to 80 000 particles over 7 s, takes days: ci here)
# the scheme variants the thesis compares: Rusanov and delta-SPH with and without viscosity (the tank's
# default has none), and the Wendland kernel
five_variants="rusanov rusanov+visc delta delta+visc wendland"
part "hydrostatic default, five schemes" sphbench sweep hydrostatic --ladder default --schemes $five_variants \
    --jobs "$jobs" --results "$store"
# the dam break's scheme variants (its default is the Gaussian kernel, Rusanov and viscosity 0.02): Rusanov and
# delta-SPH each with and without the viscosity, and the Wendland kernel with the default scheme
part "dambreak default, five schemes" sphbench sweep dambreak --ladder default --schemes rusanov rusanov+visc=0 \
    delta delta+visc=0 wendland --jobs "$jobs" --results "$store"
# the soliton's and the jet's default is Rusanov without viscosity: the same five variants as the dam break's
part "soliton ci, five schemes" sphbench sweep soliton --ladder ci --schemes $five_variants --jobs "$jobs" \
    --results "$store"
# the jet's finest rung, 124 750 particles: 9 min a run with Rusanov, 14 with delta-SPH (2026-12-22)
part "jet default, five schemes" sphbench sweep jet --ladder default --schemes $five_variants --jobs "$jobs" \
    --results "$store"
# the two-phase cases' ci ladders
# hydrostatic2's default viscosity is 0.02: its variants without it, Chen's, Wendland and the weighted interface
part "hydrostatic2 ci, seven schemes" sphbench sweep hydrostatic2 --ladder ci --schemes rusanov rusanov+visc=0 \
    delta delta+visc=0 chen wendland weighted --jobs "$jobs" --results "$store"
# the bubble: its ci ladder (dx 0.2 and 0.1 m) with four variants, and its default one (0.1 and 0.05 m) with
# Rusanov and delta-SPH (at 0.05 m, 24 000 particles, 11-22 min a run with Rusanov and about 1.7 times that with
# delta-SPH on one thread, 2026-12-22; cohesion and Chen's would cost about as much as Rusanov)
part "bubble ci, four schemes, two tops" sphbench sweep bubble --ladder ci --schemes rusanov delta cohesion chen \
    --param top=closed,open --jobs "$jobs" --results "$store"
part "bubble default, Rusanov and delta-SPH, two tops" sphbench sweep bubble --ladder default --schemes rusanov \
    delta --param top=closed,open --jobs "$jobs" --results "$store"
# dambreak2: its ci rung (1.5-3.5 min a run on one thread, 2026-12-22) with both tops, and its first default
# rung, dx 0.03 m, with the closed top, Rusanov and delta-SPH (19 and 30 min); its finest default rung, dx 0.02 m,
# would take about 3.4 times the 0.03 m rung's run (the air's sound speed, 485 m/s, sets the step)
part "dambreak2 ci, four schemes, two tops" sphbench sweep dambreak2 --ladder ci --schemes rusanov delta \
    cohesion chen --param top=closed,open --jobs "$jobs" --results "$store"
part "dambreak2 dx 0.03, Rusanov and delta-SPH" sphbench sweep dambreak2 --ladder default --rungs 1 \
    --schemes rusanov delta --jobs "$jobs" --results "$store"
# the beach: its ladders start at dx 0.01 m (about fifteen hours here); single phase at dx 0.05 and 0.025 m
# (10 000 particles), two phase at dx 0.1 m with the thesis's two-phase depth
part "beach single phase, five schemes" sphbench sweep beach --ladder none --param dx=0.05,0.025 \
    --schemes $five_variants --jobs "$jobs" --results "$store"
part "beach two phase, four schemes" sphbench sweep beach --ladder none --param dx=0.1 --set model=two_phase \
    --set depth=0.7185 --schemes rusanov delta cohesion chen --jobs "$jobs" --results "$store"
# long-time drift: the tanks at rest to t sqrt(g/H) = 200 (H = 1 m: 63.86 s), 20 snapshots each; the
# two-phase tank at dx 0.1 m (its air's sound speed: 179 360 steps, 3-6 min a run on one thread, 2026-12-22)
part "hydrostatic drift, five schemes" sphbench sweep hydrostatic --ladder none --param dx=0.05 --set t_end=63.86 \
    --set snapshots=20 --schemes $five_variants --jobs "$jobs" --results "$store"
part "hydrostatic2 drift, five schemes" sphbench sweep hydrostatic2 --ladder none --param dx=0.1 \
    --set t_end=63.86 --set snapshots=20 --schemes rusanov delta chen wendland weighted --jobs "$jobs" \
    --results "$store"

# the soliton's run-up against a/h (ci flume) and its breaking threshold (5 m flume), both at dx 0.0125 m:
# docs/results/soliton_studies.md, linked from the index
soliton_studies() {
    # beside the store, not in it: the report reads every folder of the store as a case's runs
    local runup="${store%/}.studies/soliton_runup_sweep" breaking="${store%/}.studies/soliton_breaking_sweep"
    mkdir -p "$runup" "$breaking" docs/results/soliton_studies
    python benchmarks/soliton_runup_sweep.py --out "$runup" > "$runup/table.txt"
    python benchmarks/soliton_breaking_sweep.py --out "$breaking" > "$breaking/table.txt"
    cp "$runup/runup_sweep.png" docs/results/soliton_studies/
    {
        echo "# soliton: run-up against a/h, and the breaking threshold"
        echo
        echo "Made by benchmarks/publish_report.sh (benchmarks/soliton_runup_sweep.py and"
        echo "benchmarks/soliton_breaking_sweep.py, their defaults: dx = 0.0125 m, 8 particles per depth)."
        echo
        echo "## Maximum run-up on the wall against a/h (2.5 m flume)"
        echo
        echo "![run-up against a/h](soliton_studies/runup_sweep.png)"
        echo
        sed 's/^/    /' "$runup/table.txt"
        echo
        echo "## Breaking threshold, bisection on a/h (5 m flume; the thesis: 0.70 < a/h <= 0.75 at dx = 2.5 mm)"
        echo
        sed 's/^/    /' "$breaking/table.txt"
        echo
        echo "The ladder to 32 particles per depth, where the wave breaks from a/h = 0.75 as the thesis's does at 40,"
        echo "and where the wave's energy goes: [soliton_ladder.md](soliton_ladder.md)."
    } > docs/results/soliton_studies.md
}
part "soliton studies" soliton_studies

# how reproducible the beach's impact scores are at dx 0.025 m: four members perturbed at round-off by their
# snapshot schedule (about 10 min each on one thread): docs/results/beach_spread.md, linked from the index
beach_spread() {
    local spread="${store%/}.studies/beach_spread"
    mkdir -p "$spread"
    python benchmarks/beach_spread.py --out "$spread" > "$spread/table.txt"
    {
        echo "# beach: the spread of the impact scores over runs perturbed at round-off"
        echo
        echo "Made by benchmarks/publish_report.sh (benchmarks/beach_spread.py, its defaults: dx = 0.025 m, the"
        echo "shape snapshots from 7.5, 7.5003, 7.5006 and 7.5009 s). Verdicts per member: P pass, F fail, r reported."
        echo
        sed 's/^/    /' "$spread/table.txt"
    } > docs/results/beach_spread.md
}
part "beach spread" beach_spread

note="${SPHBENCH_REPORT_NOTE:-}${SPHBENCH_REPORT_NOTE:+ }Wall time of each part of benchmarks/publish_report.sh \
(runs already in the store are not rerun): ${costs}."
sphbench report --results "$store" --publish --note "$note"
