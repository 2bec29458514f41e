#!/usr/bin/env bash
# The tests, in two tiers.
#   tools/test.sh          the quick tier: installs the dependencies, builds
#                          the program and the tests (no benchmarks), runs
#                          every test but the long whole-run families listed
#                          in tests/long_tests.txt (the goldens, the
#                          determinism runs, the shield's scenario families).
#                          Run it after a change, before a commit.
#   tools/test.sh --full   everything CI runs (.ci/run): the benchmarks built
#                          too, every test, then the sanitizer build's suites
#                          and the fuzzers (tools/sanitize.sh). Run it before
#                          a merge, or when a change touches the tick, the
#                          safety method or the outputs' numbers.
set -euo pipefail
cd "$(dirname "$0")/.."
full=0
case "${1:-}" in
  --full) full=1 ;;
  "") ;;
  *) echo "usage: tools/test.sh [--full]   (quick tier by default; --full: every test, sanitizers, fuzzers)" >&2
     exit 2 ;;
esac
tools/setup.sh
bench=OFF; [[ $full -eq 1 ]] && bench=ON
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DSAFECELL_BUILD_BENCH=$bench >/dev/null
cmake --build build -j"$(nproc)" >/dev/null
if [[ $full -eq 0 ]]; then
  # One regular expression from the list (comments and blank lines dropped).
  long=$(grep -v -e '^#' -e '^[[:space:]]*$' tests/long_tests.txt | paste -sd'|')
  ctest --test-dir build -j"$(nproc)" --output-on-failure -E "$long"
  echo "test.sh: the quick tier passed (tools/test.sh --full adds $(ctest --test-dir build -N -R "$long" | grep -c 'Test *#') long tests, the sanitizers and the fuzzers)"
  exit 0
fi
ctest --test-dir build -j"$(nproc)" --output-on-failure
# The sanitizer build of the module suites and the fuzzers (bounded time).
exec tools/sanitize.sh
