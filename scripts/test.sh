#!/usr/bin/env bash
# Builds orient with warnings as errors and runs every test: a plain build, then the same tests
# under AddressSanitizer + UndefinedBehaviorSanitizer, then a consumer project built against
# the installed package (find_package(orient)), then every fuzz target for a few seconds on its
# corpus (clang, libFuzzer; docs/reliability.md).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh fuzz
jobs=$(nproc)

echo "== build and test (Release, -Werror) ==" >&2
cmake -S . -B build/test -DCMAKE_BUILD_TYPE=Release -DORIENT_WERROR=ON >/dev/null
cmake --build build/test -j"$jobs"
ctest --test-dir build/test --output-on-failure -j"$jobs"

echo "== the same tests under ASan + UBSan ==" >&2
cmake -S . -B build/sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DORIENT_WERROR=ON \
  -DORIENT_SANITIZE=address,undefined -DORIENT_BUILD_BENCH=OFF >/dev/null
cmake --build build/sanitize -j"$jobs"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build/sanitize --output-on-failure -j"$jobs"

echo "== consumer project against the installed package ==" >&2
rm -rf build/prefix build/consumer
cmake --install build/test --prefix "$PWD/build/prefix" >/dev/null
cmake -S tests/consumer -B build/consumer -DCMAKE_PREFIX_PATH="$PWD/build/prefix" >/dev/null
cmake --build build/consumer -j"$jobs"
build/consumer/orient_consumer

echo "== fuzz targets, ${FUZZ_SECONDS:-5} s each ==" >&2
scripts/fuzz.sh "${FUZZ_SECONDS:-5}"
