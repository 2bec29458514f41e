#!/usr/bin/env bash
# No OpenCV, FCL or Bullet header is reachable from the headers a client of
# the simulation includes (issue "the house in order"): each header below is
# preprocessed alone with the compiler's -H, which lists every file it opens,
# and the list must name none of those libraries' headers. The libraries'
# own include folders are passed too, so that a header that does include
# one compiles and is named, rather than failing on a missing file.
#   heavy_headers.sh CXX SOURCE_DIR INCLUDE_DIR...
set -uo pipefail
cxx=$1 src=$2
shift 2
includes=(-I"$src" -I"$src/apps")
for d in "$@"; do
  IFS=';' read -ra parts <<< "$d"
  for p in "${parts[@]}"; do [[ -n $p ]] && includes+=(-I"$p"); done
done
headers=(sim/cell_simulation.h sim/validation_stage.h twin/cell_clearance.h twin/cell_world.h twin/clearance_query.h
         apps/runner/run.h)
[[ -n ${HEAVY_HEADERS_EXTRA:-} ]] && headers+=($HEAVY_HEADERS_EXTRA)  # e.g. perception/watcher_observer.h: must fail
status=0
for h in "${headers[@]}"; do
  if ! out=$(echo "#include \"$h\"" | "$cxx" -std=c++17 -fsyntax-only -H "${includes[@]}" -x c++ - 2>&1); then
    echo "FAIL $h does not compile alone:"
    echo "$out" | grep -v '^\.' | head -5
    status=1
    continue
  fi
  opened=$(echo "$out" | grep -E '^\.+ ' | sed 's/^\.* //')
  heavy=$(echo "$opened" | grep -E 'opencv2?/|/fcl/|/bullet/|btBullet|LinearMath/|BulletCollision/')
  if [[ -n $heavy ]]; then
    echo "FAIL $h reaches: $(echo "$heavy" | head -3 | tr '\n' ' ')"
    status=1
  else
    echo "ok   $h ($(echo "$opened" | wc -l) headers opened, none of OpenCV, FCL, Bullet)"
  fi
done
exit $status
