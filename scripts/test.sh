#!/usr/bin/env bash
# Installs what is missing, builds Release, runs the whole test suite with ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
ctest --test-dir build --output-on-failure -j"${JOBS:-$(nproc)}" --timeout 900
# The libFuzzer harnesses (URDF loader, config parser, policy/model/table readers), 30 s each,
# when clang with libFuzzer is installed (setup.sh installs it; without it they are skipped).
if command -v clang++ >/dev/null && echo 'extern "C" int LLVMFuzzerTestOneInput(const unsigned char*, unsigned long) { return 0; }' |
     clang++ -x c++ -fsanitize=fuzzer -o /dev/null - 2>/dev/null; then
  scripts/fuzz.sh "${FUZZ_SECONDS:-30}"
else
  echo "test.sh: clang++ with libFuzzer not found: fuzz harnesses skipped (apt-get install clang libclang-rt-dev)"
fi
