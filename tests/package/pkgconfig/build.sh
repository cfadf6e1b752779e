#!/usr/bin/env bash
# A consumer of an installed silo through pkg-config, with no build system:
#   PKG_CONFIG_PATH=PREFIX/lib/pkgconfig tests/package/pkgconfig/build.sh OUTDIR
# builds tests/package/main.cpp into OUTDIR/consumer_core (silo.pc: the
# header-only core) and OUTDIR/consumer_formats (silo-formats.pc) and runs
# both.  CXX and CXXFLAGS are honoured (default: c++, -O1 -Wall -Wextra);
# C++20 is the consumer's to ask for (a .pc file cannot say it).
set -euo pipefail
out=${1:?usage: build.sh OUTDIR}
src="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/main.cpp"
cxx=${CXX:-c++}
read -r -a flags <<<"${CXXFLAGS:--O1 -Wall -Wextra}"
mkdir -p "$out"
set -x
# shellcheck disable=SC2046 # word splitting of pkg-config's output is intended
"$cxx" -std=c++20 "${flags[@]}" -DSILO_PACKAGE_CORE_ONLY "$src" -o "$out/consumer_core" $(pkg-config --cflags --libs silo)
# shellcheck disable=SC2046
"$cxx" -std=c++20 "${flags[@]}" "$src" -o "$out/consumer_formats" $(pkg-config --cflags --libs silo-formats)
"$out/consumer_core"
"$out/consumer_formats"
