#!/usr/bin/env bash
# Installs the dependencies, builds, and runs the default scenario headless.
# Outputs: out/paper/{timeseries.csv,events.csv,summary.json,...} and the
# safety report out/paper/report.html.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target safecell >/dev/null
exec build/safecell run scenarios/paper.yaml --out out/paper --report "$@"
