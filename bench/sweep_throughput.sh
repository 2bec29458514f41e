#!/usr/bin/env bash
# Sweep throughput: runs per minute of `safecell sweep` on scenarios/paper.yaml
# with 1 and 2 threads (--jobs) and 1 and 2 MPI ranks, ideal perception and
# the watchers. Each configuration is a fresh sweep of the same K runs
# (varying the crossing speed); the figure is K / wall time. One run at a
# time per job or rank (a sweep renders a run's cameras on one thread).
# usage: bench/sweep_throughput.sh [K_IDEAL=12] [K_WATCHERS=6]    (build/safecell must exist)
set -euo pipefail
cd "$(dirname "$0")/.."
k_ideal=${1:-12}
k_watchers=${2:-6}
bin=$PWD/build/safecell
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
printf '%-9s %-10s %5s %9s %10s\n' perception how runs "wall s" "runs/min"
for mode in ideal watchers; do
  k=$k_ideal; dur=100
  [[ $mode == watchers ]] && { k=$k_watchers; dur=40; }
  args=(sweep scenarios/paper.yaml --runs "$k" --vary "operator.script[1].speed=0.6:1.2"
        --perception "$mode" --duration "$dur" --seed 3)
  for how in "threads 1" "threads 2" "mpi 1" "mpi 2"; do
    set -- $how
    out=$work/$mode-$1-$2
    start=$(date +%s.%N)
    if [[ $1 == threads ]]; then
      "$bin" "${args[@]}" --jobs "$2" --out "$out" > /dev/null
    else
      mpirun --allow-run-as-root --oversubscribe -np "$2" "$bin" "${args[@]}" --out "$out" > /dev/null
    fi
    wall=$(echo "$(date +%s.%N) - $start" | bc)
    printf '%-9s %-10s %5d %9.1f %10.2f\n' "$mode" "$1 x$2" "$k" "$wall" "$(echo "$k * 60 / $wall" | bc -l)"
  done
done
