#!/usr/bin/env bash
# scripts/test.sh - build silo and run every test: the README's test command.
#
#   scripts/test.sh [--cmake-only | --meson-only] [--sanitize] [--fuzz SECONDS] [--werror]
#
# Default: installs missing packages (scripts/install-deps.sh), then
#   CMake (Release, build dir build/)        -> ctest
#   Meson (release, build dir build-meson/)  -> meson test
# and checks that both builds' silo-tests hold the same doctest test cases
# (`silo-tests --count` and `-ltc`), so the two builds cannot drift apart.
# After the CMake build, scripts/package-test.sh installs it into a temporary
# prefix and builds the consumers of tests/package/ (find_package, pkg-config,
# Meson subproject): cases "package: install|cmake|example|pkgconfig|meson".
#   --cmake-only / --meson-only  only one of the two builds
#   --sanitize      instead: clang ASan+UBSan build in build-asan/ (CMake,
#                   SILO_SANITIZE=address;undefined), suite run with halt_on_error
#   --fuzz SECONDS  instead: libFuzzer build in build-fuzz/ (clang); every
#                   target of fuzz/targets.txt fuzzes a temporary copy of its
#                   seed corpus for SECONDS; crashing inputs are kept in
#                   build-fuzz/artifacts/NAME/ (the path is printed)
#   (--sanitize and --fuzz combine with each other and with --cmake-only /
#   --meson-only, which then also run.)
#   --werror        warnings are errors (SILO_WARNINGS_AS_ERRORS / warnings_as_errors)
#   --summarize FILE  only print the summary of the case records in FILE
#                   (written by earlier runs through SILO_TEST_RESULTS=FILE,
#                   which appends this run's records; used by .ci/run)
#
# Output: each runner's log, doctest's summary lines per build, then a
# summary that ends with one line "N passed, N failed".  It counts test cases:
# every doctest case, every other registered test (fuzz corpus replays) and
# every fuzz target, each once however many builds ran it (a case failed if
# it failed in any build).  A build that fails, or test lists that differ
# between the builds, count as one failed case each.  Exit status 0 only if
# nothing failed.
set -uo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT" || exit 1

run_cmake=1 run_meson=1 run_asan=0 fuzz_seconds=0 werror=0 summarize_only=
explicit_main=0
usage() { sed -n '2,35p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; }
while (($#)); do
  case "$1" in
    --cmake-only) run_cmake=1 run_meson=0 explicit_main=1 ;;
    --meson-only) run_cmake=0 run_meson=1 explicit_main=1 ;;
    --sanitize) run_asan=1 ;;
    --fuzz)
      shift
      if [[ ! "${1:-}" =~ ^[1-9][0-9]*$ ]]; then
        echo "test.sh: --fuzz needs a number of seconds" >&2
        exit 2
      fi
      fuzz_seconds=$1 ;;
    --werror) werror=1 ;;
    --summarize)
      shift
      [[ -f "${1:-}" ]] || { echo "test.sh: --summarize needs a results file" >&2; exit 2; }
      summarize_only=$1 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "test.sh: unknown option '$1' (try --help)" >&2; exit 2 ;;
  esac
  shift
done
if ((run_asan || fuzz_seconds)) && ((!explicit_main)); then
  run_cmake=0 run_meson=0
fi

JOBS=$(nproc 2>/dev/null || echo 2)
WORK=$(mktemp -d "${TMPDIR:-/tmp}/silo-test.XXXXXX")
RESULTS="$WORK/results" # lines: PASS|FAIL <tab> case name
: >"$RESULTS"
trap 'rm -rf "$WORK"' EXIT
T0=$SECONDS

section() { printf '\n==== %s ====\n' "$*"; }
record() { printf '%s\t%s\n' "$1" "$2" >>"$RESULTS"; }
elapsed() { echo "($((SECONDS - $1)) s)"; }

# Print the last lines of a log when a step fails.
show_tail() {
  echo "---- last 40 lines of $1 ----"
  tail -n 40 "$1"
  echo "----"
}

# Final summary; exits.
finish() {
  section "summary $(elapsed "$T0")"
  if [[ -n "${SILO_TEST_RESULTS:-}" ]]; then
    cat "$RESULTS" >>"$SILO_TEST_RESULTS"
  fi
  local passed failed
  # A case fails if any build failed it; it passes if every build passed it.
  sort -t$'\t' -k2 "$RESULTS" | awk -F'\t' '
    { if (!($2 in st)) { st[$2] = $1; order[++n] = $2 } else if ($1 == "FAIL") st[$2] = "FAIL" }
    END { for (i = 1; i <= n; i++) if (st[order[i]] == "FAIL") print "FAILED: " order[i] }'
  passed=$(awk -F'\t' '{ if (!($2 in st)) st[$2] = $1; else if ($1 == "FAIL") st[$2] = "FAIL" }
                       END { c = 0; for (k in st) if (st[k] == "PASS") c++; print c }' "$RESULTS")
  failed=$(awk -F'\t' '{ if (!($2 in st)) st[$2] = $1; else if ($1 == "FAIL") st[$2] = "FAIL" }
                       END { c = 0; for (k in st) if (st[k] == "FAIL") c++; print c }' "$RESULTS")
  echo "$passed passed, $failed failed"
  ((failed == 0))
  exit $?
}

# Doctest cases of one build: every name of `silo-tests -ltc` passes unless
# the runner log has a doctest block for it with an ERROR (doctest prints a
# "TEST CASE:" block for every failure and for every MESSAGE).
#   doctest_results LABEL SILO_TESTS_BINARY RUNNER_LOG RUNNER_FAILED(0/1)
doctest_results() {
  local label=$1 bin=$2 log=$3 runner_failed=$4
  local names="$WORK/$label.names" failed="$WORK/$label.failed"
  if [[ ! -x "$bin" ]]; then
    record FAIL "build: $label (no silo-tests binary)"
    return
  fi
  "$bin" -ltc 2>/dev/null | grep -v -e '^\[doctest\]' -e '^=\{20,\}$' | sed '/^$/d' >"$names"
  awk '
    /^=====+$/ { if (name != "" && bad) print name; name = ""; bad = 0; next }
    /^TEST CASE: / { sub(/^TEST CASE: +/, ""); name = $0; next }
    / ERROR: |^ERROR: |FATAL ERROR|CRASHED/ { bad = 1 }
    END { if (name != "" && bad) print name }' "$log" | sort -u >"$failed"
  while IFS= read -r n; do
    if grep -Fxq -- "$n" "$failed"; then record FAIL "doctest: $n"; else record PASS "doctest: $n"; fi
  done <"$names"
  # Failed names that -ltc does not list (should not happen) still count.
  grep -Fxv -f "$names" "$failed" | while IFS= read -r n; do record FAIL "doctest: $n"; done
  echo "-- $label: doctest summary"
  if grep -E '^\[doctest\] (test cases|assertions|Status)' "$log"; then
    if ((runner_failed)) && [[ ! -s "$failed" ]] && grep -q '^\[doctest\] Status: SUCCESS' "$log"; then
      : # silo-tests passed; another test failed (recorded by the caller)
    elif ((runner_failed)) && [[ ! -s "$failed" ]] && grep -q '^\[doctest\] Status: FAILURE' "$log"; then
      record FAIL "silo-tests [$label]: failed without a failing case in the log"
    fi
  else
    echo "(no doctest summary in $log: silo-tests did not finish)"
    record FAIL "silo-tests [$label]: crashed, timed out or did not run"
  fi
}

# The non-doctest tests of a runner (name<TAB>OK|FAIL lines on stdin).
other_results() {
  while IFS=$'\t' read -r name status; do
    [[ "$name" == "silo-tests" ]] && continue
    if [[ "$status" == OK ]]; then record PASS "test: $name"; else record FAIL "test: $name"; fi
  done
}

warning_count() { grep -c -E '(^|: )warning: ' "$1" || true; }

cmake_build() { # DIR LABEL cmake-args...
  local dir=$1 label=$2
  shift 2
  local gen=()
  [[ -f "$dir/CMakeCache.txt" ]] || gen=(-G Ninja)
  local log="$WORK/$label.build.log"
  echo "+ cmake -S . -B $dir ${gen[*]} $*"
  if ! cmake -S . -B "$dir" "${gen[@]}" "$@" >"$log" 2>&1; then
    show_tail "$log"
    record FAIL "build: $label (configure)"
    return 1
  fi
  echo "+ cmake --build $dir -j $JOBS"
  if ! cmake --build "$dir" -j "$JOBS" >>"$log" 2>&1; then
    grep -E 'error|FAILED' "$log" | head -n 30
    show_tail "$log"
    record FAIL "build: $label (compile)"
    return 1
  fi
  echo "$label build: $(warning_count "$log") compiler warnings"
  grep -E '(^|: )warning: ' "$log" | sort -u | head -n 20
  return 0
}

ctest_run() { # DIR LABEL
  local dir=$1 label=$2 rc=0
  local out="$WORK/$label.ctest.out" log="$WORK/$label.ctest.log"
  echo "+ ctest --test-dir $dir --output-on-failure -j $JOBS"
  ctest --test-dir "$dir" --output-on-failure -j "$JOBS" >"$out" 2>&1 || rc=$?
  # Every test's output (copied before the ctest -N below rewrites it).
  cp "$dir/Testing/Temporary/LastTest.log" "$log" 2>/dev/null || : >"$log"
  grep -v -E '^\s*$' "$out" | grep -E -v '^\[doctest\] (doctest version|run with)' | tail -n 60
  # Registered tests, and how each ended ("1/2 Test #1: name ....   Passed").
  ctest --test-dir "$dir" -N 2>/dev/null | sed -n 's/^ *Test *#[0-9]*: //p' | while IFS= read -r t; do
    if grep -q -E "Test +#[0-9]+: $t \.+ +Passed" "$out"; then
      printf '%s\tOK\n' "$t"
    else
      printf '%s\tFAIL\n' "$t"
    fi
  done | tee "$WORK/$label.tests" | other_results
  local silo_failed=0
  grep -q -P '^silo-tests\tFAIL' "$WORK/$label.tests" && silo_failed=1
  if grep -q -P '^silo-tests\t' "$WORK/$label.tests"; then
    doctest_results "$label" "$dir/silo-tests" "$log" "$silo_failed"
  fi
  return $rc
}

if [[ -n "$summarize_only" ]]; then
  cp "$summarize_only" "$RESULTS"
  SILO_TEST_RESULTS=
  finish
fi

# ---------------------------------------------------------------------------
section "dependencies"
deps_flags=()
((run_asan || fuzz_seconds)) && deps_flags+=(--with-clang)
if ! "$ROOT/scripts/install-deps.sh" "${deps_flags[@]}" </dev/null; then
  record FAIL "build: dependencies (scripts/install-deps.sh)"
  finish
fi

werror_cmake=() werror_meson=()
if ((werror)); then
  werror_cmake=(-DSILO_WARNINGS_AS_ERRORS=ON)
  werror_meson=(-Dwarnings_as_errors=true)
else
  werror_cmake=(-DSILO_WARNINGS_AS_ERRORS=OFF)
  werror_meson=(-Dwarnings_as_errors=false)
fi

# ---------------------------------------------------------------------------
if ((run_cmake)); then
  t=$SECONDS
  section "CMake: build/ (Release)"
  cmake_ok=0
  if cmake_build build cmake -DCMAKE_BUILD_TYPE=Release -DSILO_BUILD_TESTS=ON -DSILO_BUILD_TOOLS=ON \
       -DSILO_BUILD_FUZZ=ON -DSILO_FUZZ_ENGINE=replay -DSILO_SANITIZE= "${werror_cmake[@]}"; then
    cmake_ok=1
    ctest_run build cmake
  fi
  echo "cmake: done $(elapsed "$t")"
fi

# ---------------------------------------------------------------------------
if ((run_meson)); then
  t=$SECONDS
  section "Meson: build-meson/ (release)"
  mlog="$WORK/meson.build.log"
  meson_ok=0
  mopts=(--buildtype=release -Dtests=true -Dtools=true -Dfuzz=true -Dfuzz_engine=replay "${werror_meson[@]}")
  ok=1
  if [[ -f build-meson/build.ninja ]]; then
    echo "+ meson setup --reconfigure build-meson ${mopts[*]}"
    meson setup --reconfigure build-meson "${mopts[@]}" >"$mlog" 2>&1 ||
      { echo "+ meson setup --wipe build-meson ${mopts[*]}"; meson setup --wipe build-meson "${mopts[@]}" >"$mlog" 2>&1; } || ok=0
  else
    echo "+ meson setup build-meson ${mopts[*]}"
    meson setup build-meson "${mopts[@]}" >"$mlog" 2>&1 || ok=0
  fi
  if ((!ok)); then
    show_tail "$mlog"
    record FAIL "build: meson (setup)"
  else
    echo "+ meson compile -C build-meson -j $JOBS"
    if ! meson compile -C build-meson -j "$JOBS" >>"$mlog" 2>&1; then
      grep -E 'error|FAILED' "$mlog" | head -n 30
      show_tail "$mlog"
      record FAIL "build: meson (compile)"
    else
      meson_ok=1
      echo "meson build: $(warning_count "$mlog") compiler warnings"
      grep -E '(^|: )warning: ' "$mlog" | sort -u | head -n 20
      echo "+ meson test -C build-meson --print-errorlogs --num-processes $JOBS"
      mrc=0
      meson test -C build-meson --print-errorlogs --num-processes "$JOBS" >"$WORK/meson.test.out" 2>&1 || mrc=$?
      grep -E -v '^\[doctest\] (doctest version|run with)' "$WORK/meson.test.out" | grep -v -E '^\s*$' | tail -n 60
      python3 - build-meson/meson-logs/testlog.json >"$WORK/meson.tests" <<'EOF'
import json, sys
seen = {}
for line in open(sys.argv[1], encoding="utf-8", errors="replace"):
    line = line.strip()
    if line:
        t = json.loads(line)
        seen[t["name"]] = "OK" if t["result"] in ("OK", "EXPECTEDFAIL", "SKIP") else "FAIL"
for name, status in seen.items():
    print(f"{name}\t{status}")
EOF
      other_results <"$WORK/meson.tests"
      silo_failed=0
      grep -q -P '^silo-tests\tFAIL' "$WORK/meson.tests" && silo_failed=1
      if grep -q -P '^silo-tests\t' "$WORK/meson.tests"; then
        doctest_results meson build-meson/silo-tests build-meson/meson-logs/testlog.txt "$silo_failed"
      fi
    fi
  fi
  echo "meson: done $(elapsed "$t")"
fi

# ---------------------------------------------------------------------------
# Both builds must hold the same doctest cases and register the same tests
# (checked only when both were built in this run: never against a stale binary).
if ((run_cmake && run_meson && cmake_ok && meson_ok)); then
  section "CMake and Meson agree"
  count_of() { "$1" --count 2>/dev/null | sed -n 's/.*filters: *\([0-9][0-9]*\).*/\1/p'; }
  c_cmake=$(count_of build/silo-tests) c_meson=$(count_of build-meson/silo-tests)
  build/silo-tests -ltc 2>/dev/null | grep -v -e '^\[doctest\]' -e '^=\{20,\}$' | sort >"$WORK/cmake.ltc"
  build-meson/silo-tests -ltc 2>/dev/null | grep -v -e '^\[doctest\]' -e '^=\{20,\}$' | sort >"$WORK/meson.ltc"
  cut -f1 "$WORK/cmake.tests" 2>/dev/null | sort >"$WORK/cmake.reg"
  cut -f1 "$WORK/meson.tests" 2>/dev/null | sort >"$WORK/meson.reg"
  drift=0
  if [[ -z "$c_cmake" || "$c_cmake" != "$c_meson" ]] || ! cmp -s "$WORK/cmake.ltc" "$WORK/meson.ltc"; then
    drift=1
    echo "DRIFT: CMake's silo-tests has ${c_cmake:-?} doctest test cases, Meson's has ${c_meson:-?}."
    echo "       Both builds read lists/tests.txt; a difference means one build is stale or reads it differently."
    echo "       (< only in CMake's build, > only in Meson's)"
    diff "$WORK/cmake.ltc" "$WORK/meson.ltc" | grep '^[<>]'
  else
    echo "doctest test cases: CMake $c_cmake, Meson $c_meson (same names)"
  fi
  if [[ -s "$WORK/cmake.reg" && -s "$WORK/meson.reg" ]]; then
    if ! cmp -s "$WORK/cmake.reg" "$WORK/meson.reg"; then
      drift=1
      echo "DRIFT: ctest and meson test register different tests (< ctest only, > meson only):"
      diff "$WORK/cmake.reg" "$WORK/meson.reg" | grep '^[<>]'
    else
      echo "registered tests: $(paste -sd' ' "$WORK/cmake.reg") (same in both)"
    fi
  fi
  ((drift)) && record FAIL "check: CMake and Meson builds hold the same tests"
fi

# ---------------------------------------------------------------------------
# Every public header compiles alone with the embedded flags (-fno-exceptions
# -fno-rtti -Werror, g++ and clang++): scripts/check-headers.sh, one case.
if ((run_cmake || run_meson)); then
  t=$SECONDS
  section "headers: each of include/silo alone, -fno-exceptions -fno-rtti -Werror"
  hlog="$WORK/headers.log"
  echo "+ scripts/check-headers.sh"
  if "$ROOT/scripts/check-headers.sh" >"$hlog" 2>&1; then
    tail -n 1 "$hlog"
    record PASS "check: public headers compile alone (-fno-exceptions -fno-rtti -Werror)"
  else
    grep -v '^ok ' "$hlog" | head -n 60
    record FAIL "check: public headers compile alone (-fno-exceptions -fno-rtti -Werror)"
  fi
  echo "headers: done $(elapsed "$t")"
fi

# ---------------------------------------------------------------------------
# Packaging: install build/ (already built: no compiling) into a temporary
# prefix, build and run tests/package/'s consumers against it and against this
# source tree as a Meson subproject (which compiles silo_formats once more).
if ((run_cmake && cmake_ok)); then
  t=$SECONDS
  section "package: install build/, consumers in tests/package/"
  pkg_flags=(--build-dir build)
  ((werror)) && pkg_flags+=(--werror)
  echo "+ scripts/package-test.sh ${pkg_flags[*]}"
  "$ROOT/scripts/package-test.sh" "${pkg_flags[@]}" >"$WORK/package.out" 2>&1
  cat "$WORK/package.out"
  sed -n 's/^\(PASS\|FAIL\) \(package: [a-z]*\).*/\1 \2/p' "$WORK/package.out" >"$WORK/package.cases"
  while read -r status name; do record "$status" "$name"; done <"$WORK/package.cases"
  [[ -s "$WORK/package.cases" ]] || record FAIL "package: scripts/package-test.sh (no result)"
  echo "package: done $(elapsed "$t")"
fi

# ---------------------------------------------------------------------------
if ((run_asan)); then
  t=$SECONDS
  section "ASan + UBSan (clang): build-asan/"
  # -O1 with line tables (-g1: enough for sanitizer stack traces, much less
  # to compile than -g) and assertions on (no NDEBUG); every target instrumented.
  if cmake_build build-asan asan -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
       "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1" "-DSILO_SANITIZE=address;undefined" \
       -DSILO_BUILD_TESTS=ON -DSILO_BUILD_TOOLS=ON -DSILO_BUILD_FUZZ=ON -DSILO_FUZZ_ENGINE=replay "${werror_cmake[@]}"; then
    export ASAN_OPTIONS="halt_on_error=1:abort_on_error=1:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1"
    export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
    echo "ASAN_OPTIONS=$ASAN_OPTIONS"
    echo "UBSAN_OPTIONS=$UBSAN_OPTIONS"
    ctest_run build-asan asan
    unset ASAN_OPTIONS UBSAN_OPTIONS
  fi
  echo "asan: done $(elapsed "$t")"
fi

# ---------------------------------------------------------------------------
if ((fuzz_seconds)); then
  t=$SECONDS
  section "libFuzzer (clang): build-fuzz/, ${fuzz_seconds} s per target"
  if cmake_build build-fuzz fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
       "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1" -DSILO_FUZZ_ENGINE=libfuzzer -DSILO_SANITIZE= \
       -DSILO_BUILD_TESTS=OFF -DSILO_BUILD_TOOLS=OFF -DSILO_BUILD_FUZZ=ON "${werror_cmake[@]}"; then
    mapfile -t targets < <(grep -v -e '^\s*#' -e '^\s*$' fuzz/targets.txt | tr -d ' \t\r')
    for name in "${targets[@]}"; do
      bin="$ROOT/build-fuzz/fuzz/fuzz_$name"
      corpus="$WORK/fuzz-$name/corpus"
      artifacts="$ROOT/build-fuzz/artifacts/$name"
      flog="$WORK/fuzz-$name.log"
      mkdir -p "$corpus" "$artifacts"
      cp -R "fuzz/corpus/$name/." "$corpus/"
      dict=()
      [[ -f "fuzz/dict/$name.dict" ]] && dict=("-dict=$ROOT/fuzz/dict/$name.dict")
      seeds=$(find "$corpus" -type f | wc -l)
      echo "+ fuzz_$name -max_total_time=$fuzz_seconds -timeout=10 -rss_limit_mb=2048 ${dict[*]} -artifact_prefix=$artifacts/ <copy of fuzz/corpus/$name: $seeds seeds>"
      frc=0
      # libFuzzer checks leaks per input too (SILO_FUZZ_LEAKS=0 turns that off
      # where LeakSanitizer cannot run, e.g. under ptrace restrictions).
      (cd "$WORK/fuzz-$name" && ASAN_OPTIONS="detect_leaks=${SILO_FUZZ_LEAKS:-1}" UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1" \
        "$bin" -max_total_time="$fuzz_seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
          "${dict[@]}" -artifact_prefix="$artifacts/" "$corpus") >"$flog" 2>&1 || frc=$?
      execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$flog" | tail -n 1)
      if [[ -z "$execs" ]]; then
        execs=$(grep -E '^#[0-9]+' "$flog" | tail -n 1 | sed 's/^#\([0-9]*\).*/\1/')
      fi
      rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$flog" | tail -n 1)
      added=$(sed -n 's/^stat::new_units_added: *//p' "$flog" | tail -n 1)
      last=$(grep -E '^#[0-9]+' "$flog" | tail -n 1)
      echo "fuzz_$name: ${execs:-0} executions in ${fuzz_seconds} s (${rate:-?}/s), ${added:-0} new corpus inputs; last status: ${last:-none}"
      if ((frc)); then
        echo "fuzz_$name: FAILED (exit $frc)"
        grep -E -A 30 '^==[0-9]+==|runtime error|fuzz property violated|deadly signal|ERROR: libFuzzer' "$flog" | head -n 60
        kept=$(find "$artifacts" -type f -newer "$corpus" 2>/dev/null)
        if [[ -n "$kept" ]]; then
          echo "fuzz_$name: crashing input kept in:"
          sed 's/^/    /' <<<"$kept"
          echo "    replay it: build-fuzz/fuzz/fuzz_$name <file>   (or build/fuzz/fuzz_$name <file> without libFuzzer)"
        fi
        cp "$flog" "$artifacts/fuzz.log" && echo "fuzz_$name: full log kept in $artifacts/fuzz.log"
        record FAIL "fuzz: fuzz_$name (${fuzz_seconds} s)"
      else
        record PASS "fuzz: fuzz_$name (${fuzz_seconds} s)"
      fi
    done
  fi
  echo "fuzz: done $(elapsed "$t")"
fi

finish
