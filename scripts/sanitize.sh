#!/usr/bin/env bash
# The default test suite (ctest -LE validation) built with g++ under
# AddressSanitizer + UndefinedBehaviorSanitizer, in build-asan/.
# Every sanitizer report stops the program that made it (-fno-sanitize-recover=all,
# halt_on_error), so a finding fails its test and this script exits non-zero.
#   bash scripts/sanitize.sh            # configure, build, run
#   ASAN_BUILD=dir JOBS=N bash scripts/sanitize.sh
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${ASAN_BUILD:-build-asan}
JOBS=${JOBS:-2}

bash scripts/install_deps.sh

# -O1 -g1: usable stack traces (functions, files and lines; -g1 keeps the line
# tables and drops the rest of the debug information, which made up much of
# the build's time) at a bearable speed. _GLIBCXX_ASSERTIONS adds
# libstdc++'s bounds checks (vector::operator[] and friends), which catch an
# index past size() but within capacity that ASan cannot see.
flags="-O1 -g1 -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=all -D_GLIBCXX_ASSERTIONS"
cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=g++ \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" > /dev/null
cmake --build "$BUILD" -j "$JOBS"

export ASAN_OPTIONS=${ASAN_OPTIONS:-halt_on_error=1:detect_leaks=1:detect_stack_use_after_return=1:strict_string_checks=1}
# The restart test's checks on a 500-sphere fill instead of 1500 (tests/restart_test.py).
export DEMIX_RESTART_COUNT=${DEMIX_RESTART_COUNT:-500}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
cd "$BUILD"
ctest --output-on-failure -j "$JOBS" -LE "validation|long"
