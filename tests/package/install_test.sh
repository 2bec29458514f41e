#!/usr/bin/env bash
# The installed package as a user meets it (CTest: package.install_consume):
#   cmake --install BUILD --prefix TMP/prefix, the layout checked; the
#   installed program runs an installed scenario from another folder; the
#   consumer project (tests/package/consumer) is configured with
#   find_package(safecell) against that prefix only, built, and run.
#   install_test.sh BUILD_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
prefix=$tmp/prefix

fail() { echo "install_test: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$prefix" > "$tmp/install.log" || { cat "$tmp/install.log"; fail "cmake --install failed"; }
for f in bin/safecell lib/cmake/safecell/safecellConfig.cmake lib/cmake/safecell/safecellConfigVersion.cmake \
         lib/cmake/safecell/safecellTargets.cmake lib/libsafecell_runner.a include/safecell/runner/run.h \
         include/safecell/scenario/scenario.h include/safecell/safecell_build_info.h \
         share/safecell/scenarios/paper.yaml share/safecell/assets/worker/smart5six_worker.urdf \
         share/safecell/scenarios/calibration/paper_cell.json share/man/man1/safecell.1 \
         share/bash-completion/completions/safecell lib/safecell/libsafecell_video.so; do
  [[ -e $prefix/$f ]] || fail "the install has no $f"
done
head -1 "$prefix/share/man/man1/safecell.1" | grep -q '^\.TH SAFECELL 1' || fail "safecell.1 does not start with .TH"
for verb in run report validate sweep calibrate; do
  grep -q "^\.SS $verb\$" "$prefix/share/man/man1/safecell.1" || fail "safecell.1 has no section for '$verb'"
done

# The installed program, from a folder that is neither the source nor the build tree.
cd "$tmp"
"$prefix/bin/safecell" --version | grep -q '^safecell 0\.' || fail "safecell --version"
"$prefix/bin/safecell" run "$prefix/share/safecell/scenarios/paper.yaml" --duration 2 --out "$tmp/run" > "$tmp/run.log" \
  || { cat "$tmp/run.log"; fail "the installed safecell did not run the installed paper.yaml"; }
[[ -f $tmp/run/summary.json ]] || fail "the installed run wrote no summary.json"
# The video plugin, found from the installed program (lib/safecell/).
"$prefix/bin/safecell" render "$prefix/share/safecell/scenarios/paper.yaml" --video --duration 0.2 --out "$tmp/video" \
  > "$tmp/render.log" 2>&1 || { cat "$tmp/render.log"; fail "the installed safecell could not write a video"; }
[[ -s $tmp/video/wa1.avi ]] || fail "no video from the installed safecell"

# A consumer that sees only the installed prefix.
cmake -S "$here/consumer" -B "$tmp/consumer" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release \
  > "$tmp/consumer.log" 2>&1 || { cat "$tmp/consumer.log"; fail "find_package(safecell) failed"; }
cmake --build "$tmp/consumer" -j 2 >> "$tmp/consumer.log" 2>&1 || { cat "$tmp/consumer.log"; fail "the consumer did not build"; }
"$tmp/consumer/consumer" "$tmp/consumer_run" || fail "the consumer did not run"
[[ -f $tmp/consumer_run/summary.json ]] || fail "the consumer's run wrote no summary.json"
echo "install_test: installed, ran, and a consumer built against $prefix"
