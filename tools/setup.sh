#!/usr/bin/env bash
# Installs the Debian 12 packages safecell builds against, by name.
# Idempotent: packages already installed are skipped and nothing is printed.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libeigen3-dev          # control/, twin/ linear algebra
  liburdfdom-dev         # twin/: URDF parsing
  liborocos-kdl-dev      # twin/: chain kinematics (FK, Jacobians, J_dot q_dot)
  libbullet-dev          # twin/: the collision world, the clearance cross-check
  libfcl-dev libccd-dev  # twin/: the clearance reference (FCL with libccd's GJK)
  libassimp-dev          # twin/: meshes in, scene snapshots out
  libopencv-dev          # perception/: camera model, detection; the video plugin (videoio)
  libpng-dev             # apps/runner: the program's PNG images
  libyaml-cpp-dev        # apps/runner: scenario files
  nlohmann-json3-dev     # apps/runner: summary.json
  libcli11-dev           # apps/: the command line (CLI11)
  libssl-dev             # apps/runner: the scenario's SHA-256 (OpenSSL libcrypto)
  libgtest-dev           # tests/
  libbenchmark-dev       # bench/
  gnuplot-nox            # validation/: the report's plots
  chromium               # tests/: the report looked at as a person sees it (headless screenshot)
  openmpi-bin libopenmpi-dev  # apps/: `mpirun -np R safecell sweep` (OpenMPI)
  pybind11-dev python3-dev python3-numpy python3-pytest  # apps/python: `import safecell` (tests: pytest)
  python3-matplotlib     # examples/: the paper's Fig. 6 from Python
  libjs-three            # apps/runner: replay.html plays the replay with three.js (inlined)
  dpkg-dev fakeroot      # cpack -G DEB: the .deb package (dpkg-shlibdeps names its dependencies)
  debootstrap            # tests/package: the .deb installed on a clean Debian 12 root
  clang libclang-rt-14-dev  # tools/sanitize.sh: ASan + UBSan build, libFuzzer harnesses (tests/fuzz)
)

# Node.js for the replay's test (the Khronos glTF validator, tools/gltf):
# the machine's own when it has one, else Debian's.
command -v node >/dev/null && command -v npm >/dev/null || packages+=(nodejs npm)

# The validator from the npm registry, at the version of tools/gltf/package-lock.json.
npm_tools() {
  if [[ ! -d tools/gltf/node_modules/gltf-validator ]]; then
    echo "safecell setup: npm ci in tools/gltf (the Khronos glTF validator)"
    npm ci --prefix tools/gltf --no-audit --no-fund --loglevel=error >/dev/null
  fi
}
cd "$(dirname "$0")/.."

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]} == 0)); then
  npm_tools
  exit 0
fi

echo "safecell setup: installing ${missing[*]}"
sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "setup.sh: need root or sudo to apt-get install ${missing[*]}" >&2; exit 1; }
  sudo_cmd=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
npm_tools
