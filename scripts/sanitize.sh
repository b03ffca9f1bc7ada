#!/usr/bin/env bash
# Builds the whole project and its test suite with AddressSanitizer + UndefinedBehaviorSanitizer
# (gcc, build-asan/) and runs ctest there. Any sanitizer report fails the test it occurs in.
# Slow (the suite runs several times slower than Release): run it niced before resolving an issue.
# usage: scripts/sanitize.sh [ctest args...]
set -euo pipefail
cd "$(dirname "$0")/.."
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
# Release keeps the optimiser (and NDEBUG undefined, see CMakeLists.txt); -g1 gives file:line
# in reports; UBSan aborts on its first finding instead of printing and going on. Without
# object-size: Simbody's Mat/Vec hand out rows by reinterpreting their storage
# (SimTKcommon/internal/Mat.h), which that check flags on every model.
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" \
  -DCMAKE_CXX_FLAGS="-g1 -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize=object-size -fno-sanitize-recover=undefined" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" >/dev/null
start=$(date +%s)
nice cmake --build build-asan -j"${JOBS:-$(nproc)}"
built=$(date +%s)
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
nice ctest --test-dir build-asan --output-on-failure -j"${JOBS:-$(nproc)}" --timeout 3000 "$@"
echo "sanitize.sh: build $((built - start)) s, tests $(($(date +%s) - built)) s"
