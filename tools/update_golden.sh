#!/usr/bin/env bash
# Rewrites tests/golden/NAME.json from fresh runs of every scenario in
# scenarios/ (or of the NAMEs given), keeping each file's tolerances. For a
# change meant to move the figures: run it, review `git diff tests/golden`,
# commit the files with the change.
# usage: tools/update_golden.sh [NAME...]
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target golden_test safecell >/dev/null
filter="Scenarios/Golden.*"
if (($# > 0)); then
  filter=$(printf 'Scenarios/Golden.KeyFiguresMatchTheGoldenFile/%s:' "$@")
  filter=${filter%:}
fi
SAFECELL_UPDATE_GOLDEN=1 build/tests/golden_test --gtest_filter="$filter" --gtest_brief=1 | grep -E "wrote|FAILED" || true
git status --short tests/golden
