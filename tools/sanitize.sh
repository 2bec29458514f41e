#!/usr/bin/env bash
# The sanitizer build and the fuzzers (CI runs this after the test suite).
#   - clang with AddressSanitizer + UndefinedBehaviorSanitizer
#     (float-cast-overflow included, every report fatal) in build-san/;
#   - the unit tests there (the module suites; the whole-run suites of
#     runner/ stay in the Release build);
#   - each libFuzzer harness of tests/fuzz/ for RUNS executions (at most
#     MAX_SECONDS each) on a copy of its committed seed corpus: the scenario
#     and URDF harnesses one after another on one core while the suites use
#     the other, the mesh harness on that core once the suites are done,
#     twice: in its UBSan-only build and under ASan (tests/fuzz/CMakeLists.txt
#     says why). Measured here: suites 203 s then mesh 98 + 61 s on one
#     core, scenario 201 s + URDF 109 s on the other. Any crash fails the script and leaves the input in
#     build-san/fuzz-crashes/.
# usage: tools/sanitize.sh [RUNS] [MAX_SECONDS]   (default 100000 300: CI;
#        a longer run: tools/sanitize.sh 1000000 3600)
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-100000}
max_secs=${2:-300}
tools/setup.sh
CC=clang CXX=clang++ cmake -S . -B build-san -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS="-O1" \
  -DCMAKE_CXX_FLAGS_DEBUG="-gline-tables-only" \
  -DSAFECELL_FUZZ=ON -DSAFECELL_WERROR=OFF -DSAFECELL_BUILD_BENCH=OFF >/dev/null
suites=(control_test scenario_test twin_test perception_test validation_test sim_test)
cmake --build build-san -j"$(nproc)" --target "${suites[@]}" fuzz_scenario fuzz_urdf fuzz_mesh fuzz_mesh_ubsan >/dev/null

# Leaks inside urdfdom and assimp are suppressed (tests/fuzz/lsan.supp says why).
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export LSAN_OPTIONS=suppressions=$PWD/tests/fuzz/lsan.supp

# fuzz HARNESS...: the harnesses one after another.
fuzz() {
  mkdir -p build-san/fuzz-crashes
  for h in "$@"; do
    corpus=build-san/fuzz-corpus/$h
    rm -rf "$corpus" && mkdir -p "$corpus" && cp tests/fuzz/corpus/"${h%_ubsan}"/* "$corpus"/
    log=build-san/fuzz_$h.log
    # Under ASan the mesh harness runs at OBJ speed (tests/fuzz/CMakeLists.txt):
    # a fifth of the time; its UBSan-only build makes the count.
    cap=$max_secs; [[ $h == mesh ]] && cap=$(( max_secs / 5 ))
    start=$(date +%s)
    if ! build-san/tests/fuzz/fuzz_$h "$corpus" -runs="$runs" -max_total_time="$cap" -print_final_stats=1 \
         -timeout=10 -rss_limit_mb=4096 -artifact_prefix=build-san/fuzz-crashes/$h- > "$log" 2>&1; then
      echo "  fuzz_$h: FOUND A CRASH (inputs in build-san/fuzz-crashes/, log $log)"
      return 1
    fi
    execs=$(grep -Eo 'stat::number_of_executed_units: *[0-9]+' "$log" | grep -Eo '[0-9]+$')
    cov=$(grep -Eo 'cov: [0-9]+' "$log" | tail -1 | grep -Eo '[0-9]+')
    echo "  fuzz_$h: $execs executions in $(( $(date +%s) - start )) s, coverage $cov edges, 0 crashes"
  done
}
fuzz scenario urdf > build-san/fuzz.summary 2>&1 &
fuzz_pid=$!

echo "== unit tests under ASan + UBSan"
# The whole-run tests of sim_test (a 150 s scenario each, minutes under
# ASan) run in the Release suite; the sanitizers see the stages' own tests.
# Likewise perception_test's two-vest sweep over the cell (24 layouts,
# several renders and detections each: 55 s under ASan) and the walk out of
# an image across its edge (a render a step: 8 s in Release; alone under
# ASan 317 s of CPU, most of the suite's 476 s in a clean clone's full
# tier): the other Watchers and ViewFootprint tests run
# the same renderer, detector, footprint and fusion under the sanitizers.
declare -A filter=([sim_test]="-FormationGeometry.TheEnvelopePosedFromTheReferenceHoldsTheRobotsOverAWholeRun:TwoPersons.*"
                   [perception_test]="-Watchers.EachVestColourFindsItsOwnPersonAndNeverTheOther:ViewFootprint.AVestAtTheImagesEdgeIsFlaggedAndItsBiasCovered")
for t in "${suites[@]}"; do
  start=$(date +%s)
  if ! build-san/tests/"$t" --gtest_brief=1 --gtest_filter="${filter[$t]:-*}" > build-san/"$t".log 2>&1; then
    tail -40 build-san/"$t".log
    echo "sanitize.sh: $t FAILED under the sanitizers (log: build-san/$t.log)" >&2
    pkill -P "$fuzz_pid" 2>/dev/null || true
    kill "$fuzz_pid" 2>/dev/null || true
    exit 1
  fi
  echo "  $t: $(grep -Eo '[0-9]+ tests? from [0-9]+ test suites? ran' build-san/"$t".log | tail -1), passed ($(( $(date +%s) - start )) s)"
done


fuzz mesh_ubsan mesh > build-san/fuzz2.summary 2>&1 &
fuzz2_pid=$!

echo "== fuzzers, $runs executions each (at most $max_secs s)"
fuzz_ok=0
wait "$fuzz_pid" || fuzz_ok=1
wait "$fuzz2_pid" || fuzz_ok=1
cat build-san/fuzz.summary build-san/fuzz2.summary
if [[ $fuzz_ok -ne 0 ]]; then
  tail -40 build-san/fuzz_*.log | tail -60
  echo "sanitize.sh: a fuzzer found a crash (inputs in build-san/fuzz-crashes/)" >&2
  exit 1
fi
