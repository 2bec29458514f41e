#!/usr/bin/env bash
# Installs the dependencies, builds everything, and runs the whole test suite (CTest).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" >/dev/null
exec ctest --test-dir build -j"$(nproc)" --output-on-failure
