#!/usr/bin/env bash
# Do two builds write the same outputs? Runs each scenario with both
# programs and compares timeseries.csv and events.csv byte for byte, and
# summary.json without the fields that name the build or the wall clock
# (program, date, wall_time_s, real_time_factor). The check behind
# "outputs byte-identical" in a refactor's commit.
#
#   tools/same_outputs.sh OLD_SAFECELL NEW_SAFECELL [--perception ideal|watchers] [--duration S] SCENARIO...
#
# OLD_SAFECELL: e.g. a clean clone of the last commit, built
# (git worktree add /tmp/before HEAD; cmake + make safecell there).
# Exit status 0 when every scenario matches, 1 otherwise.
set -euo pipefail

if [[ $# -lt 3 ]]; then
  sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
old=$1 new=$2
shift 2
extra=()
scenarios=()
while [[ $# -gt 0 ]]; do
  case $1 in
    --perception|--duration) extra+=("$1" "$2"); shift 2 ;;
    *) scenarios+=("$1"); shift ;;
  esac
done

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
strip() {  # summary.json without the build's and the clock's fields
  python3 - "$1" <<'EOF'
import json, sys
j = json.load(open(sys.argv[1]))
for k in ("program", "date", "wall_time_s", "real_time_factor"):
    j.pop(k, None)
print(json.dumps(j, indent=1, sort_keys=True))
EOF
}

status=0
for sc in "${scenarios[@]}"; do
  name=$(basename "$sc" .yaml)
  "$old" run "$sc" "${extra[@]}" --out "$work/old_$name" > /dev/null
  "$new" run "$sc" "${extra[@]}" --out "$work/new_$name" > /dev/null
  same=yes
  for f in timeseries.csv events.csv; do
    cmp -s "$work/old_$name/$f" "$work/new_$name/$f" || { same=no; echo "$name: $f differs"; }
  done
  if ! diff <(strip "$work/old_$name/summary.json") <(strip "$work/new_$name/summary.json") > "$work/diff_$name"; then
    same=no
    echo "$name: summary.json differs:"
    head -20 "$work/diff_$name"
  fi
  rows=$(($(wc -l < "$work/new_$name/timeseries.csv") - 1))
  echo "$name ${extra[*]}: $([[ $same == yes ]] && echo "the same ($rows rows)" || echo DIFFERENT)"
  [[ $same == yes ]] || status=1
done
exit $status
