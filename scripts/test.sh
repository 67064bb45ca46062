#!/usr/bin/env bash
# Set up (scripts/setup.sh), build in Release, then run the whole test suite through ctest.
#
# Optional second stage, DERG_SANITIZE_TESTS=1: builds the suite with AddressSanitizer and
# UndefinedBehaviorSanitizer (CMake option DERG_SANITIZE=ON) into build-asan and runs ctest there.
#
# Environment (all optional): DERG_BUILD_DIR, DERG_JOBS (see scripts/setup.sh),
#   DERG_SANITIZE_TESTS=1   also run the sanitizer stage
#   DERG_ASAN_BUILD_DIR     build directory of the sanitizer stage (default: build-asan)
#   DERG_CTEST_ARGS         extra ctest arguments, e.g. "-R governor" (split on spaces)
#   DERG_ASAN_CTEST_ARGS    extra ctest arguments of the sanitizer stage only, e.g. "-E swarm512"
set -euo pipefail

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo_root"

log() { printf '[test] %s\n' "$*" >&2; }
extra=()
# shellcheck disable=SC2206
[[ -n "${DERG_CTEST_ARGS:-}" ]] && extra=(${DERG_CTEST_ARGS})

# OpenMP threads that spin while waiting starve the other tests ctest runs in parallel on a busy
# machine (one governor test went from 11 s to a 200 s timeout); sleeping waits avoid that.
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-passive}"

t0=$SECONDS
bash scripts/setup.sh
build_dir="${DERG_BUILD_DIR:-build}"
t1=$SECONDS
status=0
ctest --test-dir "$build_dir" --output-on-failure -j2 --no-tests=error "${extra[@]}" || status=$?
t2=$SECONDS
log "release: set-up + build $((t1 - t0)) s, ctest $((t2 - t1)) s, exit $status"

if [[ "${DERG_SANITIZE_TESTS:-0}" == "1" ]]; then
  asan_dir="${DERG_ASAN_BUILD_DIR:-build-asan}"
  # Set before the build too: test discovery runs the instrumented binaries.
  # Leaks inside the system's GL/X11 libraries are not ours: scripts/lsan.supp lists them.
  export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:strict_string_checks=1}"
  export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$repo_root/scripts/lsan.supp:print_suppressions=0}"
  export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
  # Same packages; separate build dir; no benchmarks (they are not run by ctest).
  DERG_BUILD_DIR="$asan_dir" DERG_BUILD_TYPE=RelWithDebInfo \
    DERG_CMAKE_ARGS="-DDERG_SANITIZE=ON -DDERG_BUILD_BENCH=OFF" bash scripts/setup.sh
  t3=$SECONDS
  asan_extra=()
  # shellcheck disable=SC2206
  [[ -n "${DERG_ASAN_CTEST_ARGS:-}" ]] && asan_extra=(${DERG_ASAN_CTEST_ARGS})
  asan_status=0
  ctest --test-dir "$asan_dir" --output-on-failure -j2 --no-tests=error "${extra[@]}" "${asan_extra[@]}" \
    || asan_status=$?
  t4=$SECONDS
  log "sanitizers: build $((t3 - t2)) s, ctest $((t4 - t3)) s, exit $asan_status"
  ((status != 0)) || status=$asan_status
fi
exit "$status"
