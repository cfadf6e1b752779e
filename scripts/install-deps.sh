#!/usr/bin/env bash
# Install the Debian 12 packages that silo's builds and tests need, and only
# those that are missing (checked with dpkg-query; nothing else is touched).
#
#   scripts/install-deps.sh [--with-clang] [--check]
#
#   --with-clang  also clang and libclang-rt-14-dev (libFuzzer, ASan, UBSan),
#                 for scripts/test.sh --sanitize and --fuzz
#   --check       only report what is missing (exit 1 if anything is)
#
# As root it runs apt-get update and apt-get install (noninteractive); as
# another user it prints the exact sudo line to run and exits 1.  Exit 0 means
# everything is installed.
set -euo pipefail

packages=(g++ cmake ninja-build meson pkg-config libeigen3-dev libstb-dev libtinygltf-dev
          nlohmann-json3-dev doctest-dev)
clang_packages=(clang libclang-rt-14-dev)
check_only=0

for arg in "$@"; do
  case "$arg" in
    --with-clang) packages+=("${clang_packages[@]}") ;;
    --check) check_only=1 ;;
    -h|--help) sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "install-deps.sh: unknown option '$arg' (try --help)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  if [[ "$status" != "install ok installed" ]]; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#packages[@]} packages are installed"
  exit 0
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
