#!/usr/bin/env bash
# Installs the dependencies, builds everything, runs the whole test suite
# (CTest), then the sanitizer build's suites and the fuzzers (tools/sanitize.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" >/dev/null
ctest --test-dir build -j"$(nproc)" --output-on-failure
# The sanitizer build of the module suites and the fuzzers (bounded time).
exec tools/sanitize.sh
