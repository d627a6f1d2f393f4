#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/, clang, ASan + UBSan) in build-fuzz and runs each for
# SECONDS (default 600), one after the other, then prints the executions per target from
# libFuzzer's final stats. Fails when any target finds a crash, a leak, a timeout or an
# out-of-memory; the reproducer is then in build-fuzz/crashes/<target>/.
#
#   scripts/fuzz.sh [SECONDS] [TARGET...]     e.g. scripts/fuzz.sh 30 camera_yaml frames_csv
#
# The seeds in fuzz/corpus/<target>/ are only read; what the fuzzer learns goes to
# build-fuzz/corpus/<target>/, which later runs start from. JOBS (default 2) builds in parallel.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-600}
shift || true
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  targets=(depth_png colour_png camera_yaml frames_csv labels_jsonl detector_model
           orientation_model pipeline)
fi
build=build-fuzz

CC=clang CXX=clang++ cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DORIENT_BUILD_FUZZ=ON -DORIENT_BUILD_TESTS=OFF -DORIENT_BUILD_APPS=OFF \
  -DORIENT_BUILD_BENCH=OFF -DORIENT_INSTALL=OFF >/dev/null
cmake --build "$build" -j"${JOBS:-2}" --target "${targets[@]/#/fuzz_}"

failed=()
summary=()
for t in "${targets[@]}"; do
  corpus="$build/corpus/$t"
  crashes="$build/crashes/$t"
  log="$build/fuzz-$t.log"
  mkdir -p "$corpus" "$crashes"
  extra=()
  # pipeline inputs are tiles of at most 80x60 depth values (fuzz/pipeline.cpp).
  [ "$t" = pipeline ] && extra=(-max_len=9601)
  echo "== fuzz_$t for ${seconds} s ==" >&2
  status=0
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$build/fuzz/fuzz_$t" "$corpus" "fuzz/corpus/$t" -max_total_time="$seconds" -timeout=30 \
    -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$crashes/" "${extra[@]}" \
    >"$log" 2>&1 || status=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  summary+=("$(printf '%-18s %10s executions in %s s  %s' "$t" "${execs:-?}" "$seconds" \
    "$([ $status -eq 0 ] && echo ok || echo "FAILED (see $log)")")")
  [ $status -eq 0 ] || failed+=("$t")
done
printf '%s\n' "${summary[@]}"
if [ ${#failed[@]} -gt 0 ]; then
  echo "crashes in: ${failed[*]} (reproducers in $build/crashes/)" >&2
  exit 1
fi
