#!/usr/bin/env bash
# Builds the libFuzzer harnesses (tests/fuzz/fuzz_*.cpp, Clang with ASan + UBSan) into
# <build-dir> and runs each for <seconds> on its kept corpus (tests/fuzz/corpus/<harness>/).
# Prints the executions and findings per harness; exits non-zero if any harness crashed
# (a failed check, a sanitizer report, a timeout or running out of memory).
#
#   tests/fuzz/run_fuzzers.sh <build-dir> [seconds-per-harness, default 60]
#
# New inputs found during a run go to <build-dir>/fuzz-work/<harness>/ (the kept corpus is only
# read); a crashing input is saved as <build-dir>/fuzz-artifacts/<harness>-crash-<sha1> and can
# be replayed with <build-dir>/tests/fuzz/<harness> <file>.
set -uo pipefail

if [ $# -lt 1 ]; then
  echo "usage: $0 <build-dir> [seconds-per-harness]" >&2
  exit 2
fi
build=$1
seconds=${2:-60}
source_dir=$(cd "$(dirname "$0")/../.." && pwd)
harnesses="fuzz_kf fuzz_ekf fuzz_ukf fuzz_hybrid fuzz_steady_state"

# A configured build directory is reused as it is (the sanitize preset's, for one, builds the
# harnesses); otherwise it is configured here. No build type: Eigen's own assertions stay on;
# the harness flags set -O1 -g.
mkdir -p "$build"
if [ -f "$build/CMakeCache.txt" ]; then
  grep -Eq '^MICROKF_BUILD_FUZZERS:[A-Z]+=(ON|TRUE|1)$' "$build/CMakeCache.txt" || {
    echo "$build is configured without MICROKF_BUILD_FUZZERS=ON" >&2
    exit 2
  }
else
  cmake -S "$source_dir" -B "$build" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE= \
    -DMICROKF_BUILD_FUZZERS=ON -DMICROKF_BUILD_EXAMPLES=OFF -DMICROKF_BUILD_BENCHMARKS=OFF \
    -DMICROKF_WARNINGS_AS_ERRORS=ON > "$build/fuzz-configure.log" 2>&1 || { cat "$build/fuzz-configure.log"; exit 1; }
fi
# shellcheck disable=SC2086
cmake --build "$build" --target $harnesses -j2 || exit 1

export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
mkdir -p "$build/fuzz-artifacts"
status=0
total=0
for h in $harnesses; do
  work="$build/fuzz-work/$h"
  mkdir -p "$work"
  log="$build/fuzz-work/$h.log"
  start=$(date +%s)
  "$build/tests/fuzz/$h" -max_total_time="$seconds" -print_final_stats=1 -timeout=10 \
    -rss_limit_mb=2048 -artifact_prefix="$build/fuzz-artifacts/$h-" \
    "$work" "$source_dir/tests/fuzz/corpus/$h" > "$log" 2>&1
  rc=$?
  elapsed=$(( $(date +%s) - start ))
  execs=$(awk '/stat::number_of_executed_units/ {print $2}' "$log" | tail -n 1)
  corpus=$(find "$work" "$source_dir/tests/fuzz/corpus/$h" -type f | wc -l)
  total=$(( total + ${execs:-0} ))
  if [ $rc -eq 0 ]; then
    echo "$h: ${execs:-?} executions in ${elapsed} s, corpus $corpus inputs, findings: none"
  else
    status=1
    echo "$h: ${execs:-?} executions in ${elapsed} s, FINDING (exit $rc); log $log"
    grep -E "fuzz check failed|runtime error|ERROR: |SUMMARY" "$log" | head -n 5
    ls -t "$build/fuzz-artifacts/" | grep "^$h-" | head -n 1
  fi
done
echo "fuzzing: $total executions in all, $( [ $status -eq 0 ] && echo "no findings" || echo "findings above")"
exit $status
