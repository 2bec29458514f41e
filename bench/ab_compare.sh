#!/usr/bin/env bash
# Compares Google Benchmark binaries on a noisy machine: ROUNDS rounds, each
# running every binary once (interleaved, pinned to one core), and prints
# each benchmark's minimum per binary (the least disturbed of its runs).
# usage: bench/ab_compare.sh FILTER BINARY_A BINARY_B [...] [-- ROUNDS]
#   e.g. cp build/bench/bench_control /tmp/before; (change, build);
#        bench/ab_compare.sh 'BM_RenderFrame' /tmp/before build/bench/bench_control
set -euo pipefail
if [[ $# -lt 3 ]]; then
  sed -n 2,7p "$0" >&2
  exit 2
fi
filter=$1
shift
rounds=5
bins=()
while [[ $# -gt 0 ]]; do
  if [[ $1 == -- ]]; then
    rounds=$2
    break
  fi
  bins+=("$1")
  shift
done
for ((i = 0; i < rounds; ++i)); do
  for b in "${bins[@]}"; do
    taskset -c 0 "$b" --benchmark_filter="$filter" --benchmark_min_time=0.3 2>/dev/null |
      awk -v b="$b" '/^BM/ {print b, $1, $2, $3}'
  done
done | sort -k1,2 -k3g | awk '{k = $1 " " $2; if (!(k in m)) {m[k] = 1; print k, "min", $3, $4}}'
