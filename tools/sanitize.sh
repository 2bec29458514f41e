#!/usr/bin/env bash
# The sanitizer build and the fuzzers (CI runs this after the test suite).
#   - clang with AddressSanitizer + UndefinedBehaviorSanitizer
#     (float-cast-overflow included, every report fatal) in build-san/;
#   - the unit tests there (the module suites; the whole-run suites of
#     runner/ stay in the Release build);
#   - each libFuzzer harness of tests/fuzz/ for SECONDS (default 60) on a
#     copy of its committed seed corpus; any crash fails the script and
#     leaves the input in build-san/fuzz-crashes/.
# usage: tools/sanitize.sh [SECONDS]     (longer runs: tools/sanitize.sh 1200)
set -euo pipefail
cd "$(dirname "$0")/.."
secs=${1:-60}
tools/setup.sh
CC=clang CXX=clang++ cmake -S . -B build-san -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS="-O1" \
  -DSAFECELL_FUZZ=ON -DSAFECELL_WERROR=OFF -DSAFECELL_BUILD_BENCH=OFF >/dev/null
suites=(control_test scenario_test twin_test perception_test validation_test sim_test)
cmake --build build-san -j"$(nproc)" --target "${suites[@]}" fuzz_scenario fuzz_urdf fuzz_mesh >/dev/null

echo "== unit tests under ASan + UBSan"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
for t in "${suites[@]}"; do
  start=$(date +%s)
  if ! build-san/tests/"$t" --gtest_brief=1 > build-san/"$t".log 2>&1; then
    tail -40 build-san/"$t".log
    echo "sanitize.sh: $t FAILED under the sanitizers (log: build-san/$t.log)" >&2
    exit 1
  fi
  echo "  $t: $(grep -Eo '[0-9]+ tests? from [0-9]+ test suites? ran' build-san/"$t".log | tail -1), passed ($(( $(date +%s) - start )) s)"
done

echo "== fuzzers, ${secs} s each"
mkdir -p build-san/fuzz-crashes
for h in scenario urdf mesh; do
  corpus=build-san/fuzz-corpus/$h
  rm -rf "$corpus" && mkdir -p "$corpus" && cp tests/fuzz/corpus/$h/* "$corpus"/
  log=build-san/fuzz_$h.log
  if ! build-san/tests/fuzz/fuzz_$h "$corpus" -max_total_time="$secs" -print_final_stats=1 -timeout=10 \
       -rss_limit_mb=4096 -artifact_prefix=build-san/fuzz-crashes/$h- > "$log" 2>&1; then
    tail -40 "$log"
    echo "sanitize.sh: fuzz_$h found a crash (inputs in build-san/fuzz-crashes/)" >&2
    exit 1
  fi
  execs=$(grep -Eo 'stat::number_of_executed_units: *[0-9]+' "$log" | grep -Eo '[0-9]+$')
  cov=$(grep -Eo 'cov: [0-9]+' "$log" | tail -1 | grep -Eo '[0-9]+')
  echo "  fuzz_$h: $execs executions, coverage $cov edges, 0 crashes"
done
