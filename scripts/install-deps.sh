#!/usr/bin/env bash
# Installs partasm's build and test dependencies from Debian 12 packages.
#
#   scripts/install-deps.sh            build + test dependencies
#   scripts/install-deps.sh --bench    also the comparison tools used by bench/ (and qemu-user)
#   scripts/install-deps.sh --data     also sweethome3d-furniture (real furniture corpus,
#                                      docs/dataset.md; `make demo` / `make test` do not need it)
#                                      and the default catalog of Sweet Home 3D itself: the
#                                      sweethome3d package's jar, extracted to $SH3D_JAR_DIR
#                                      without the Java runtime it depends on
#
# Idempotent and quick when everything is present: apt is only called for
# packages that are missing. Works as root, or through sudo otherwise.
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config git ccache
  # libraries (see docs/architecture.md for which folder may use which)
  libeigen3-dev libcgal-dev libgmp-dev libmpfr-dev
  libassimp-dev libembree-dev libtbb-dev libnanoflann-dev  # nanoflann: k-d trees (pipeline/assembly/score.cpp)
  libegl-dev libgles-dev libegl-mesa0 libgl1-mesa-dri
  libtorch-dev libopenblas0-pthread libgloo-dev  # libgloo-dev: headers of c10d ProcessGroupGloo (model/train/distributed.cpp)
  libopenblas-dev  # cblas.h + libopenblas.so: the torch-free inference engine (model/engine/engine.cpp)
  libcli11-dev libspdlog-dev libfmt-dev nlohmann-json3-dev
  libhdf5-dev libstb-dev libssl-dev
  libzip-dev  # furniture libraries (.sh3f) read in memory (io/sh3f_library.cpp)
  libopenmpi-dev openmpi-bin
  # tests
  libgtest-dev libgmock-dev libbenchmark-dev
  clang libclang-rt-14-dev  # libFuzzer targets of tests/fuzz (scripts/fuzz.sh, make fuzz-test)
  python3 python3-numpy python3-h5py
  blender  # re-reads every kind of GLB partasm writes with Blender's glTF importer (tests/cli/glb_reread_test.cpp)

)
# node + npm run the glTF validator; take Debian's only where no node is installed already
# (a NodeSource node ships its own npm and conflicts with Debian's npm package).
if ! command -v npm >/dev/null 2>&1; then packages+=(nodejs npm); fi
if [[ "${1:-}" == "--bench" ]]; then
  # qemu-user: bench/avx2_emulated.sh (make bench-avx2) runs the benchmarks' programs on an
  # emulated AVX2-only CPU
  packages+=(python3-torch python3-open3d hyperfine qemu-user)
fi
if [[ "${1:-}" == "--data" ]]; then
  packages+=(sweethome3d-furniture)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
if ((${#missing[@]})); then
  echo "install-deps: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -q
  $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# Sweet Home 3D's default catalog (docs/dataset.md "The application's own catalog") is inside the
# application's jar; the package depends on a Java runtime and Java 3D (32 packages, `apt-get
# install -s sweethome3d`) that partasm does not need, so the package is downloaded and only its
# jar extracted, unless the package is installed.
if [[ "${1:-}" == "--data" ]]; then
  jar_dir="${SH3D_JAR_DIR:-/usr/local/share/partasm/sweethome3d}"
  if [[ ! -f /usr/share/sweethome3d/sweethome3d.jar && ! -f "$jar_dir/sweethome3d.jar" ]]; then
    tmp="$(mktemp -d)"
    trap 'rm -rf "$tmp"' EXIT
    (cd "$tmp" && apt-get download sweethome3d >/dev/null 2>&1) ||
      { $SUDO apt-get update -q && (cd "$tmp" && apt-get download sweethome3d); }
    dpkg-deb -x "$tmp"/sweethome3d_*.deb "$tmp/x"
    $SUDO mkdir -p "$jar_dir"
    $SUDO cp "$tmp/x/usr/share/sweethome3d/sweethome3d.jar" "$tmp/x/usr/share/doc/sweethome3d/copyright" "$jar_dir/"
    echo "install-deps: extracted sweethome3d $(dpkg-deb -f "$tmp"/sweethome3d_*.deb Version)'s jar to $jar_dir" >&2
  fi
fi

# The Khronos glTF validator, used by the export tests; pinned in tools/package-lock.json.
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [[ -f "$root/tools/package.json" && ! -f "$root/tools/node_modules/gltf-validator/package.json" ]]; then
  (cd "$root/tools" && npm ci --no-audit --no-fund --loglevel=error)
fi
