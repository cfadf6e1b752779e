#!/usr/bin/env bash
# scripts/package-test.sh - install silo into a temporary prefix and build and
# run the consumer projects of tests/package/ against it, as an outside
# project would use silo.
#
#   scripts/package-test.sh [--build-dir DIR] [--no-tools] [--werror] [--keep]
#
# Steps (one install, reused by every consumer):
#   install    CMake, Release: configure + build + `cmake --install DIR --prefix P`
#   cmake      tests/package/cmake: find_package(silo) (CMAKE_PREFIX_PATH=P), and
#              examples/track-video built against the installed silo::pipeline
#   example    that build of examples/track-video gives the installed silo-track's
#              track.glb, track.bvh and trajectory.csv (only when tools are installed)
#   pkgconfig  tests/package/pkgconfig/build.sh (PKG_CONFIG_PATH=P/lib/pkgconfig)
#   meson      tests/package/meson with silo as a subproject (subprojects/silo
#              -> this source tree, a symlink in a temporary copy); no install
#              involved: Meson builds silo itself
#   --build-dir DIR  build and install from DIR (kept) instead of a temporary
#                  build dir; an already configured DIR keeps its options (so
#                  scripts/test.sh passes its built build/, and the install costs
#                  no compiling)
#   --no-tools     a fresh build dir without the tools (faster; they are then
#                  not checked to install)
#   --werror       warnings are errors (silo's build and the consumers')
#   --keep         keep the temporary folder (prefix, builds) and print it
# Output: the step logs' tails on failure, and one line per step,
# "PASS package: NAME" or "FAIL package: NAME" (scripts/test.sh records them).
# Exit status 0 only if every step passed.  Nothing is written into the
# source tree (unless --build-dir points into it).
set -uo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir='' tools=ON werror=0 keep=0
while (($#)); do
  case "$1" in
    --build-dir) shift; build_dir=${1:?--build-dir needs a directory} ;;
    --no-tools) tools=OFF ;;
    --werror) werror=1 ;;
    --keep) keep=1 ;;
    -h|--help) sed -n '2,30p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "package-test.sh: unknown option '$1' (try --help)" >&2; exit 2 ;;
  esac
  shift
done

JOBS=$(nproc 2>/dev/null || echo 2)
WORK=$(mktemp -d "${TMPDIR:-/tmp}/silo-package.XXXXXX")
if ((keep)); then
  trap 'echo "package-test: kept $WORK"' EXIT
else
  trap 'rm -rf "$WORK"' EXIT
fi
PREFIX="$WORK/prefix"
if [[ -n "$build_dir" ]]; then build_dir=$(realpath -m -- "$build_dir"); else build_dir="$WORK/build"; fi
T0=$SECONDS
failed=0

# Never pick up another silo (or the caller's settings) by accident.
unset PKG_CONFIG_PATH CMAKE_PREFIX_PATH
werror_flag=() werror_cmake=OFF
((werror)) && werror_flag=(-Werror) werror_cmake=ON

result() { # PASS|FAIL NAME LOG SECONDS
  if [[ $1 == FAIL ]]; then
    failed=1
    echo "---- last 40 lines of $3 ----"
    tail -n 40 "$3"
    echo "----"
  fi
  echo "$1 package: $2 ($4 s)"
}

# --- install -----------------------------------------------------------------
t=$SECONDS
log="$WORK/install.log"
install_ok=1
{
  if [[ ! -f "$build_dir/CMakeCache.txt" ]]; then
    echo "+ cmake -S $ROOT -B $build_dir -G Ninja (Release, tools $tools, no tests or fuzzers)"
    cmake -S "$ROOT" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DSILO_BUILD_TESTS=OFF \
      -DSILO_BUILD_FUZZ=OFF -DSILO_BUILD_TOOLS=$tools -DSILO_INSTALL=ON \
      -DSILO_WARNINGS_AS_ERRORS=$werror_cmake
  fi &&
    cmake --build "$build_dir" -j "$JOBS" &&
    cmake --install "$build_dir" --prefix "$PREFIX"
} >"$log" 2>&1 || install_ok=0
if ((install_ok)); then
  # The files a consumer relies on (the tools only when the build has them).
  for f in include/silo/features/silhouette_descriptor.hpp include/silo/io/bvh.hpp lib/libsilo_formats.a \
           lib/cmake/silo/silo-config.cmake lib/cmake/silo/silo-config-version.cmake \
           lib/cmake/silo/silo-targets.cmake lib/pkgconfig/silo.pc lib/pkgconfig/silo-formats.pc \
           lib/libsilo_pipeline.a include/silo/pipeline/clip_tracker.hpp lib/pkgconfig/silo-pipeline.pc; do
    [[ -f "$PREFIX/$f" ]] || { echo "missing from the install: $f" >>"$log"; install_ok=0; }
  done
  if grep -q '^SILO_BUILD_TOOLS:BOOL=ON' "$build_dir/CMakeCache.txt"; then
    while read -r tool _; do
      [[ -x "$PREFIX/bin/$tool" ]] || { echo "missing from the install: bin/$tool" >>"$log"; install_ok=0; }
    done < <(grep -v -e '^\s*#' -e '^\s*$' "$ROOT/lists/tools.txt")
  fi
fi
if ((install_ok)); then result PASS install "$log" $((SECONDS - t)); else result FAIL install "$log" $((SECONDS - t)); fi

# --- consumers of the install ------------------------------------------------------
# Each consumer builds tests/package/main.cpp twice (core only; core + formats)
# from a copy of tests/package, and runs both.
cp -R "$ROOT/tests/package" "$WORK/src"

if ((install_ok)); then
  t=$SECONDS
  log="$WORK/cmake.log"
  if (cmake -S "$WORK/src/cmake" -B "$WORK/cmake" -G Ninja -DCMAKE_BUILD_TYPE=Debug \
        "-DCMAKE_PREFIX_PATH=$PREFIX" "-DCMAKE_CXX_FLAGS=-Wall -Wextra ${werror_flag[*]}" \
        "-DSILO_TRACK_VIDEO_SOURCE=$ROOT/examples/track-video/main.cpp" &&
      cmake --build "$WORK/cmake" -j "$JOBS" &&
      "$WORK/cmake/consumer_core" && "$WORK/cmake/consumer_formats") >"$log" 2>&1; then
    result PASS cmake "$log" $((SECONDS - t))
  else
    result FAIL cmake "$log" $((SECONDS - t))
  fi

  # examples/track-video built from the install (above) gives the installed silo-track's files:
  # a small library and a held-out walk made with the installed tools.
  if [[ -x "$PREFIX/bin/silo-track" ]]; then
    t=$SECONDS
    log="$WORK/example.log"
    ex="$WORK/example"
    if (set -e
        mkdir -p "$ex"
        "$PREFIX/bin/silo-pack" "$ROOT/data/mocap/asf-amc/02/02_01.amc" --azimuths 12 --quiet -o "$ex/walk.silo"
        "$PREFIX/bin/silo-render" "$ROOT/data/eval/mocap/asf-amc/16/16_15.amc" --frames 16 --azimuth 90 --size 320x240 \
          --quiet -o "$ex/masks"
        "$WORK/cmake/track_video" "$ex/masks" "$ex/walk.silo" "$ex/app"
        "$PREFIX/bin/silo-track" "$ex/masks" -l "$ex/walk.silo" --quiet -o "$ex/tool"
        for f in track.glb track.bvh trajectory.csv; do
          cmp "$ex/app/$f" "$ex/tool/$f"
          echo "same bytes: $f"
        done) >"$log" 2>&1; then
      result PASS example "$log" $((SECONDS - t))
    else
      result FAIL example "$log" $((SECONDS - t))
    fi
  fi

  t=$SECONDS
  log="$WORK/pkgconfig.log"
  if PKG_CONFIG_PATH="$PREFIX/lib/pkgconfig" CXXFLAGS="-O0 -Wall -Wextra ${werror_flag[*]}" \
       "$WORK/src/pkgconfig/build.sh" "$WORK/pkgconfig" >"$log" 2>&1; then
    result PASS pkgconfig "$log" $((SECONDS - t))
  else
    result FAIL pkgconfig "$log" $((SECONDS - t))
  fi
else
  echo "FAIL package: cmake (not run: no install)"
  echo "FAIL package: pkgconfig (not run: no install)"
fi

# --- meson subproject (independent of the install) ------------------------------
# buildtype plain (no -O, no -g): silo is compiled from source here, and
# the consumer needs it only to be correct, so the quickest build is best.
t=$SECONDS
log="$WORK/meson.log"
mkdir -p "$WORK/src/meson/subprojects"
ln -s "$ROOT" "$WORK/src/meson/subprojects/silo"
mwerror=()
((werror)) && mwerror=(--werror)
if (meson setup "$WORK/meson" "$WORK/src/meson" --buildtype=plain --force-fallback-for=silo,silo-formats \
      "${mwerror[@]}" &&
    grep -q "Subproject silo finished" "$WORK/meson/meson-logs/meson-log.txt" &&
    meson compile -C "$WORK/meson" -j "$JOBS" &&
    "$WORK/meson/consumer_core" && "$WORK/meson/consumer_formats") >"$log" 2>&1; then
  result PASS meson "$log" $((SECONDS - t))
else
  result FAIL meson "$log" $((SECONDS - t))
fi

echo "package-test: $((SECONDS - T0)) s"
exit $failed
