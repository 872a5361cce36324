#!/usr/bin/env bash
# Regenerate the published report (docs/results) from a results store: the stability map of the stiff cases,
# the default ladders of the cases that a 2-core workstation runs in about an hour, the ci ladders of the
# two-phase cases, then the report. Runs already in the store are skipped, so this script resumes where it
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

# stability map: largest stable CFL, short runs (a too-large step blows up within tens of steps)
part "stability jet 80 deg" sphbench stability jet --set alpha=80 --set c0=800 --dx 0.1 --t-end 0.05 \
    --results "$store" --schemes rusanov rusanov+visc delta delta+visc
part "stability soliton a/h 0.75" sphbench stability soliton --set amplitude_ratio=0.75 --dx 0.0125 \
    --t-end 0.5 --results "$store" --schemes rusanov delta
part "stability hydrostatic" sphbench stability hydrostatic --dx 0.05 --t-end 0.3 --results "$store" \
    --schemes rusanov delta

# default ladders (the soliton's default ladder, 20 000 to 80 000 particles over 7 s, takes days: ci here;
# the jet's finest default rung, 125 000 particles, about two hours: left out)
part "hydrostatic default" sphbench sweep hydrostatic --ladder default --schemes rusanov delta --jobs "$jobs" \
    --results "$store"
part "dambreak default" sphbench sweep dambreak --ladder default --jobs "$jobs" --results "$store"
part "soliton ci" sphbench sweep soliton --ladder ci --jobs "$jobs" --results "$store"
part "jet default (2 of 3 rungs)" sphbench sweep jet --ladder default --rungs 2 --jobs "$jobs" --results "$store"
# the two-phase cases' ci ladders
part "hydrostatic2 ci" sphbench sweep hydrostatic2 --ladder ci --jobs "$jobs" --results "$store"
part "bubble ci" sphbench sweep bubble --ladder ci --jobs "$jobs" --results "$store"

note="${SPHBENCH_REPORT_NOTE:-}${SPHBENCH_REPORT_NOTE:+ }Wall time of each part of benchmarks/publish_report.sh \
(runs already in the store are not rerun): ${costs}."
sphbench report --results "$store" --out docs/results --note "$note"
