#!/usr/bin/env bash
# Regenerate the published report (docs/results) from a results store: the default sweeps of the cases that
# a workstation runs in an hour, the stability map of the stiff cases, then the report. Runs already in the
# store are skipped, so this script resumes where it was stopped.
#   benchmarks/publish_report.sh [STORE]        (default results/store)
# SPHBENCH_JOBS: worker processes per sweep (default 1); SPHBENCH_REPORT_NOTE: a paragraph for the index.
# A run stored unscored (or scored with older bars) is rescored with `sphbench score FILE`.
set -euo pipefail
store="${1:-results/store}"
jobs="${SPHBENCH_JOBS:-1}"

# stability map: largest stable CFL, short runs (a too-large step blows up within tens of steps)
sphbench stability jet --set alpha=80 --set c0=800 --dx 0.1 --t-end 0.05 --results "$store" \
    --schemes rusanov rusanov+visc delta delta+visc
sphbench stability soliton --set amplitude_ratio=0.75 --dx 0.0125 --t-end 0.5 --results "$store" \
    --schemes rusanov delta
sphbench stability hydrostatic --dx 0.05 --t-end 0.3 --results "$store" --schemes rusanov delta

# default ladders (the soliton's default ladder, 20 000 to 80 000 particles over 7 s, takes days: ci here)
sphbench sweep hydrostatic --ladder default --schemes rusanov delta --jobs "$jobs" --results "$store"
sphbench sweep dambreak --ladder default --jobs "$jobs" --results "$store"
sphbench sweep soliton --ladder ci --jobs "$jobs" --results "$store"
sphbench sweep jet --ladder default --jobs "$jobs" --results "$store"

sphbench report --results "$store" --out docs/results ${SPHBENCH_REPORT_NOTE:+--note "$SPHBENCH_REPORT_NOTE"}
