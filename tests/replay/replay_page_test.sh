#!/usr/bin/env bash
# The replay as a user opens it (CTest: replay.validator_and_page):
#   the paper scenario's 100 s run replayed at 30 frames/s; the .glb under
#   20 MB and valid under the Khronos glTF validator (tools/gltf, npm
#   gltf-validator: 0 errors, 0 warnings); replay.html opened in headless
#   Chromium (software WebGL) at three moments, each showing its time and
#   its own picture (screenshots kept in BUILD/replay_shots/).
#   replay_page_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
src=$(cd "$2" && pwd)
fail() { echo "replay_page_test: $*" >&2; exit 1; }
command -v node >/dev/null || { echo "replay_page_test: safecell-skip: needs node (tools/setup.sh)"; exit 77; }
command -v chromium >/dev/null || { echo "replay_page_test: safecell-skip: needs chromium (tools/setup.sh)"; exit 77; }
[[ -d $src/tools/gltf/node_modules/gltf-validator ]] || fail "no glTF validator: run tools/setup.sh (npm ci in tools/gltf)"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
shots=$build/replay_shots
rm -rf "$shots" && mkdir -p "$shots"

"$build/safecell" run "$src/scenarios/paper.yaml" --perception ideal --out "$tmp/run" > /dev/null
"$build/safecell" replay "$tmp/run" --out "$tmp/replay/paper.glb" --rate 30 | tee "$tmp/replay.log"
glb=$tmp/replay/paper.glb html=$tmp/replay/replay.html
bytes=$(stat -c %s "$glb")
(( bytes < 20000000 )) || fail "the 100 s replay is $bytes bytes (over 20 MB)"
grep -q '10001 timeseries rows equal' "$tmp/replay.log" || fail "the replay did not check every row of the run"

node "$src/tools/gltf/validate.mjs" "$glb" "$tmp/report.json" || fail "the glTF validator found errors"
python3 - "$tmp/report.json" <<'PY' || fail "the validator's report"
import json, sys
r = json.load(open(sys.argv[1]))
i = r["issues"]
assert i["numErrors"] == 0 and i["numWarnings"] == 0, i
assert r["info"]["animationCount"] == 1, r["info"]
PY

worst=$(python3 -c "import json,sys; print('%.2f' % json.load(open(sys.argv[1]))['clearance']['min_human_t_s'])" "$tmp/run/summary.json")
chrome=(chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking
        --disable-component-update --disable-sync --use-angle=swiftshader --enable-unsafe-swiftshader
        --window-size=1200,800 --virtual-time-budget=30000)
for t in 10.00 "$worst" 90.00; do
  profile=$(mktemp -d)
  "${chrome[@]}" --user-data-dir="$profile" --dump-dom "file://$html#t=$t" > "$tmp/dom_$t.html" 2>/dev/null
  grep -q 'data-ready="yes"' "$tmp/dom_$t.html" || fail "replay.html did not load the replay (#t=$t)"
  grep -q "t = $t s" "$tmp/dom_$t.html" || fail "replay.html at #t=$t does not show t = $t s"
  rm -rf "$profile" && profile=$(mktemp -d)
  "${chrome[@]}" --user-data-dir="$profile" --screenshot="$shots/paper_t$t.png" "file://$html#t=$t" > /dev/null 2>&1
  rm -rf "$profile"
  [[ $(stat -c %s "$shots/paper_t$t.png") -gt 10000 ]] || fail "the screenshot at t = $t s is blank"
done
n=$(md5sum "$shots"/*.png | cut -d' ' -f1 | sort -u | wc -l)
[[ $n -eq 3 ]] || fail "the three moments look the same ($n distinct screenshots)"
echo "replay_page_test: $(basename "$glb") $bytes bytes, valid; replay.html $(stat -c %s "$html") bytes, shown at t = 10.00, $worst, 90.00 s ($shots)"
