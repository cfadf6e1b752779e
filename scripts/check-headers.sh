#!/usr/bin/env bash
# scripts/check-headers.sh - every public core header compiles on its own, with
# the flags of an embedded build.
#
#   scripts/check-headers.sh [--compiler CXX]...
#
# For each header under include/silo/ (found by glob, so new headers are
# checked without editing this script) and each compiler (g++, and clang++
# when installed; or the --compiler ones), one translation unit that contains
# only `#include "silo/.../x.hpp"` is compiled (-fsyntax-only) with
#   -std=c++20 -fno-exceptions -fno-rtti -Wall -Wextra -Werror
# and the Eigen include path from `pkg-config eigen3`.  A generated TU, not the
# header itself: GCC warns about `#pragma once` in a main file.  A header that
# compiles alone includes everything it uses, so include order can never
# break a user's build; and it is fit for -fno-exceptions -fno-rtti targets.
#
# Output: one line per header and compiler ("ok   g++      silo/base/point.hpp"
# or "FAIL ..." followed by the compiler's first error lines), then
# "N of M header checks passed".  Exit status 0 only if all passed.
# Runs in parallel (xargs -P nproc); a few seconds on two cores.
set -uo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT" || exit 1

compilers=()
while (($#)); do
  case "$1" in
    --compiler) shift; compilers+=("${1:?--compiler needs a name}") ;;
    -h|--help) sed -n '2,20p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "check-headers.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
  shift
done
if ((${#compilers[@]} == 0)); then
  compilers=(g++)
  command -v clang++ >/dev/null 2>&1 && compilers+=(clang++)
fi
for c in "${compilers[@]}"; do
  command -v "$c" >/dev/null 2>&1 || { echo "check-headers.sh: compiler '$c' not found" >&2; exit 2; }
done

eigen=$(pkg-config --cflags eigen3 2>/dev/null) || {
  echo "check-headers.sh: pkg-config eigen3 failed (install libeigen3-dev, scripts/install-deps.sh)" >&2
  exit 2
}

mapfile -t headers < <(cd include && find silo -type f \( -name '*.hpp' -o -name '*.h' \) | LC_ALL=C sort)
if ((${#headers[@]} == 0)); then
  echo "check-headers.sh: no headers under include/silo" >&2
  exit 2
fi

WORK=$(mktemp -d "${TMPDIR:-/tmp}/silo-headers.XXXXXX")
trap 'rm -rf "$WORK"' EXIT

# One job: compiler<TAB>header.  Writes WORK/<n>.res ("ok|FAIL compiler header") and .log.
check_one() {
  local cxx=$1 header=$2 id=$3
  local tu="$WORK/$id.cpp"
  printf '#include "%s"\n' "$header" >"$tu"
  # shellcheck disable=SC2086 # $EIGEN_FLAGS is a word list from pkg-config
  if "$cxx" -std=c++20 -fno-exceptions -fno-rtti -Wall -Wextra -Werror -fsyntax-only \
       -I"$ROOT/include" $EIGEN_FLAGS "$tu" >"$WORK/$id.log" 2>&1; then
    printf 'ok   %-8s %s\n' "$cxx" "$header" >"$WORK/$id.res"
  else
    printf 'FAIL %-8s %s\n' "$cxx" "$header" >"$WORK/$id.res"
  fi
}
export -f check_one
export WORK ROOT
export EIGEN_FLAGS="$eigen"

n=0
for c in "${compilers[@]}"; do
  for h in "${headers[@]}"; do
    printf '%s\t%s\t%d\n' "$c" "$h" "$n" >>"$WORK/jobs"
    n=$((n + 1))
  done
done
xargs -P "$(nproc 2>/dev/null || echo 2)" -L 1 -d '\n' bash -c 'IFS=$'"'"'\t'"'"' read -r c h i <<<"$0"; check_one "$c" "$h" "$i"' <"$WORK/jobs"

passed=0
for ((i = 0; i < n; i++)); do
  if [[ -f "$WORK/$i.res" ]]; then
    line=$(cat "$WORK/$i.res")
  else
    line="FAIL (did not run) job $i"
  fi
  echo "$line"
  if [[ "$line" == ok* ]]; then
    passed=$((passed + 1))
  else
    [[ -f "$WORK/$i.log" ]] && grep -E 'error|note: ' "$WORK/$i.log" | head -n 8 | sed 's/^/    /'
  fi
done
echo "$passed of $n header checks passed (${#headers[@]} headers x ${#compilers[@]} compilers: ${compilers[*]})"
((passed == n))
