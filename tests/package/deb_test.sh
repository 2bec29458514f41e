#!/usr/bin/env bash
# The .deb on a clean Debian 12 root, as a user would install it
# (tools/test.sh --package; needs root, debootstrap and Debian's archive):
#   cpack -G DEB in BUILD_DIR; debootstrap a minimal bookworm into a fresh
#   folder; apt-get install the safecell package there (its dependencies from
#   the archive, nothing from this machine); in that root, `safecell
#   --version`, the manual, and the paper scenario run, reported and replayed, a video written.
#   deb_test.sh BUILD_DIR [MIRROR]
set -euo pipefail
build=$(cd "$1" && pwd)
mirror=${2:-http://deb.debian.org/debian}
fail() { echo "deb_test: $*" >&2; exit 1; }
# Exit 77 (CTest: skipped, with the reason) where a clean root cannot be made.
[[ $(id -u) -eq 0 ]] || { echo "deb_test: safecell-skip: needs root (debootstrap, chroot)"; exit 77; }
command -v debootstrap >/dev/null || { echo "deb_test: safecell-skip: needs debootstrap (tools/setup.sh installs it)"; exit 77; }

(cd "$build" && cpack -G DEB > cpack.log 2>&1) || { tail -20 "$build/cpack.log"; fail "cpack -G DEB failed"; }
deb=$(ls "$build"/safecell_*_amd64.deb)
dev=$(ls "$build"/safecell-dev_*_amd64.deb)
echo "deb_test: $(basename "$deb") $(du -k "$deb" | cut -f1) KiB, $(basename "$dev") $(du -k "$dev" | cut -f1) KiB"

root=$(mktemp -d /var/tmp/safecell-debroot.XXXXXX)
chmod 755 "$root"  # apt's _apt user reads its lists there
cleanup() {
  for m in proc dev/pts dev; do mountpoint -q "$root/$m" && umount -l "$root/$m"; done
  rm -rf --one-file-system "$root"
}
trap cleanup EXIT
start=$(date +%s)
debootstrap --variant=minbase bookworm "$root" "$mirror" > "$root.log" 2>&1 || { tail -20 "$root.log"; fail "debootstrap failed"; }
rm -f "$root.log"
echo "deb_test: a clean bookworm root in $(( $(date +%s) - start )) s"
mount -t proc proc "$root/proc"
cp /etc/resolv.conf "$root/etc/resolv.conf"
cp "$deb" "$root/tmp/"
in_root() { chroot "$root" /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/root LANG=C.UTF-8 "$@"; }
in_root apt-get update -qq > /dev/null
start=$(date +%s)
in_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "/tmp/$(basename "$deb")" \
  > "$build/deb_install.log" 2>&1 || { tail -20 "$build/deb_install.log"; fail "apt-get install of the .deb failed"; }
echo "deb_test: installed with its dependencies in $(( $(date +%s) - start )) s"

in_root safecell --version | grep -q '^safecell ' || fail "safecell --version in the clean root"
[[ -f $root/usr/share/man/man1/safecell.1.gz || -f $root/usr/share/man/man1/safecell.1 ]] || fail "no safecell(1)"
in_root safecell run /usr/share/safecell/scenarios/paper.yaml --duration 10 --out /tmp/paper --report > "$build/deb_run.log" 2>&1 \
  || { cat "$build/deb_run.log"; fail "the installed safecell did not run the paper scenario"; }
[[ -f $root/tmp/paper/summary.json ]] || fail "no summary.json from the installed run"
[[ -f $root/tmp/paper/report.html ]] || fail "no report.html from the installed run"
grep -q '"result"' "$root/tmp/paper/summary.json" || fail "summary.json has no verdict"
in_root safecell replay /tmp/paper --out /tmp/replay/paper.glb > "$build/deb_replay.log" 2>&1 \
  || { cat "$build/deb_replay.log"; fail "the installed safecell did not replay the run"; }
[[ -s $root/tmp/replay/paper.glb && -s $root/tmp/replay/replay.html ]] || fail "no replay from the installed safecell"
in_root safecell render /usr/share/safecell/scenarios/paper.yaml --video --duration 0.2 --out /tmp/video > "$build/deb_video.log" 2>&1 \
  || { cat "$build/deb_video.log"; fail "the installed safecell could not load its video plugin"; }
[[ -s $root/tmp/video/wa1.avi ]] || fail "no video from the installed safecell"
echo "deb_test: $(in_root safecell --version); the paper scenario ran, was reported and replayed in a clean Debian 12 root"
