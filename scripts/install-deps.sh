#!/usr/bin/env bash
# Install the Debian 12 packages that silo's builds and tests need, and only
# those that are missing (checked with dpkg-query; nothing else is touched).
#
#   scripts/install-deps.sh [--with-clang] [--with-gltf-validator] [--with-cross] [--check]
#
#   --with-clang  also clang and libclang-rt-14-dev (libFuzzer, ASan, UBSan),
#                 for scripts/test.sh --sanitize and --fuzz
#   --with-cross  also the embedded targets' tools (scripts/cross-test.sh,
#                 scripts/cortex-m-test.sh): g++-aarch64-linux-gnu and qemu-user
#                 (aarch64 build, run under emulation), gcc-arm-none-eabi,
#                 libstdc++-arm-none-eabi-newlib, libnewlib-arm-none-eabi and
#                 qemu-system-arm (the bare-metal Cortex-M7 example on mps2-an500)
#   --check       only report what is missing (exit 1 if anything is)
#   --with-bench-peers  also python3-numpy and python3-opencv, so silo-bench can
#                 put OpenCV's MOG2 and distanceTransform beside its figures
#                 (bench/opencv_peers.py; never needed by the build or the tests)
#   --with-gltf-validator  also nodejs + npm (apt, as root) and the pinned Khronos
#                 glTF-Validator: npm ci in tests/gltf-validator, and three.js (the
#                 independent reader of track.glb / track.bvh): npm ci in
#                 tests/three-reader; without root and node, or if npm ci fails,
#                 it warns: those tests then skip
#   --with-video  also ffmpeg, which silo-track and silo-segment use to decode
#                 video files (the tests on the shared CASIA-B clips need it)
#
# As root it runs apt-get update and apt-get install (noninteractive); as
# another user it prints the exact sudo line to run and exits 1.  Exit 0 means
# everything is installed.
set -euo pipefail

packages=(g++ cmake ninja-build meson pkg-config libeigen3-dev libstb-dev libtinygltf-dev
          nlohmann-json3-dev doctest-dev libcli11-dev)
clang_packages=(clang libclang-rt-14-dev)
cross_packages=(g++-aarch64-linux-gnu qemu-user gcc-arm-none-eabi libstdc++-arm-none-eabi-newlib libnewlib-arm-none-eabi
                qemu-system-arm)
check_only=0
with_gltf_validator=0

for arg in "$@"; do
  case "$arg" in
    --with-clang) packages+=("${clang_packages[@]}") ;;
    --with-cross) packages+=("${cross_packages[@]}") ;;
    --check) check_only=1 ;;
    --with-gltf-validator) with_gltf_validator=1 ;;
    --with-bench-peers) packages+=(python3-numpy python3-opencv) ;;
    --with-video) packages+=(ffmpeg) ;;
    -h|--help) sed -n '2,25p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "install-deps.sh: unknown option '$arg' (try --help)" >&2; exit 2 ;;
  esac
done

if ((with_gltf_validator)); then
  # This machine's Node.js may not be Debian's package: look for the commands.
  node_packages=()
  command -v node >/dev/null 2>&1 || node_packages+=(nodejs)
  command -v npm >/dev/null 2>&1 || node_packages+=(npm)
  if ((${#node_packages[@]})) && ((check_only == 0)) && [[ $(id -u) -ne 0 ]]; then
    # Optional: do not fail the build dependencies for it.
    echo "install-deps: warning: no ${node_packages[*]} and not root, so no glTF validator (its tests skip);" \
         "to add it: sudo apt-get install -y --no-install-recommends ${node_packages[*]}, then run this again" >&2
    with_gltf_validator=0
  else
    packages+=("${node_packages[@]}")
  fi
fi

finish() { # install the validator when asked, then exit 0
  if ((with_gltf_validator)) && ((check_only == 0)); then
    local dir
    dir="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/tests/gltf-validator"
    # (Re)install when missing or not the version package.json pins.
    local want have
    want=$(cd "$dir" && node -p "require('./package.json').dependencies['gltf-validator']" 2>/dev/null || true)
    have=$(cd "$dir" && node -p "require('./node_modules/gltf-validator/package.json').version" 2>/dev/null || true)
    if [[ -z "$have" || "$have" != "$want" ]]; then
      # npm ci never rewrites the lock file; tests/gltf-validator/.npmrc keeps
      # any later `npm install` from recording download addresses in it.
      (cd "$dir" && npm ci --no-audit --no-fund --loglevel=error) ||
        echo "install-deps: warning: npm ci in tests/gltf-validator failed; the glTF validator tests will skip" >&2
    fi
    if grep -q '"resolved"' "$dir/package-lock.json"; then
      echo "install-deps: warning: tests/gltf-validator/package-lock.json records download addresses" \
           "(\"resolved\"); regenerate it there with: rm -rf node_modules package-lock.json && npm install" >&2
    fi
    # three.js, pinned the same way, for tests/three-reader/check_track.mjs.
    local three_dir="$dir/../three-reader"
    want=$(cd "$three_dir" && node -p "require('./package.json').dependencies['three']" 2>/dev/null || true)
    have=$(cd "$three_dir" && node -p "require('./node_modules/three/package.json').version" 2>/dev/null || true)
    if [[ -z "$have" || "$have" != "$want" ]]; then
      (cd "$three_dir" && npm ci --no-audit --no-fund --loglevel=error) ||
        echo "install-deps: warning: npm ci in tests/three-reader failed; the three.js reader tests will skip" >&2
    fi
  fi
  exit 0
}

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  if [[ "$status" != "install ok installed" ]]; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#packages[@]} packages are installed"
  finish
fi

echo "install-deps: missing: ${missing[*]}"
if ((check_only)); then
  exit 1
fi
if [[ $(id -u) -ne 0 ]]; then
  echo "install-deps: not root; run:" >&2
  echo "  sudo apt-get update && sudo apt-get install -y --no-install-recommends ${missing[*]}" >&2
  exit 1
fi

export DEBIAN_FRONTEND=noninteractive
apt-get update
apt-get install -y --no-install-recommends "${missing[@]}"

# Verify: a package name that apt could not resolve must not pass silently.
still=()
for p in "${missing[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || still+=("$p")
done
if ((${#still[@]})); then
  echo "install-deps: still missing after apt-get: ${still[*]}" >&2
  exit 1
fi
echo "install-deps: installed ${missing[*]}"
finish
