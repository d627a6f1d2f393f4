#!/usr/bin/env bash
# Soak test (issue 8): one orient-cli process runs the whole pipeline (shipped models, depth
# only) over FRAMES simulated frames, default 100000, and fails unless memory stayed flat and
# every output was sane.
#
#   scripts/soak.sh [FRAMES]
#
# Four scenarios of 150 frames each (a walk around a square, three people, no people at all, a
# walk around a diamond) are rendered once and put in one folder, numbered on, so that tracks
# begin and end at each cut; `orient-cli bench --repeat K` loops over it (timestamps continue)
# until FRAMES frames are done. bench checks every record (format_result_line refuses NaN and
# angles outside (-180, 180]; track ids must be positive and unique within a frame) and fails on
# the first bad one. Memory: the peak RSS at the end must be within 5 % of the peak RSS after
# the first 1000 frames (and the current RSS likewise).
#
# ORIENT_CLI names the binary to use; otherwise orient-cli is built (Release) in BUILD
# (default build-soak). The run is niced.
set -euo pipefail
cd "$(dirname "$0")/.."
frames=${1:-100000}
if [ -n "${ORIENT_CLI:-}" ]; then
  cli=$ORIENT_CLI
else
  build=${BUILD:-build-soak}
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DORIENT_BUILD_TESTS=OFF \
    -DORIENT_BUILD_BENCH=OFF >/dev/null
  cmake --build "$build" -j"${JOBS:-2}" --target orient-cli
  cli=$build/apps/orient-cli/orient-cli
fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
folder=$work/soak
mkdir -p "$folder/depth"
n=0
for scenario in walk-square:11 multi-person:12 negatives:13 walk-diamond:14; do
  name=${scenario%%:*}
  "$cli" --quiet synth --scenario "$name" --frames 150 --seed "${scenario##*:}" --out "$work/$name" \
    >/dev/null
  # The folder has the first scenario's camera. Each seed mounts the camera a little
  # differently (height 1.2-1.5 m, pitch -2..7 degrees), which shifts the others' positions a
  # little: the soak checks stability, not accuracy.
  [ -f "$folder/camera.yaml" ] || cp "$work/$name/camera.yaml" "$folder/"
  for png in "$work/$name"/depth/*.png; do
    mv "$png" "$folder/depth/$(printf '%06d.png' "$n")"
    n=$((n + 1))
  done
done

repeat=$(((frames + n - 1) / n))
echo "soak: $((n * repeat)) frames ($n-frame folder x $repeat) through $cli"
start=$(date +%s)
nice -n 10 "$cli" --quiet bench "$folder" --json --repeat "$repeat" >"$work/bench.json"
echo "soak: $(($(date +%s) - start)) s"
python3 - "$work/bench.json" <<'EOF'
import json, sys
j = json.load(open(sys.argv[1]))
print(f"soak: {j['frames']} frames, {j['persons_per_frame']:.2f} persons/frame, all records sane")
print(f"soak: pipeline median {j['pipeline_median_ms']:.3f} ms, p99 {j['pipeline_p99_ms']:.3f} ms,"
      f" {j['fps']:.0f} fps (wall clock); CPU median {j['pipeline_cpu_median_ms']:.3f} ms,"
      f" p99 {j['pipeline_cpu_p99_ms']:.3f} ms")
ok = True
for what, early, end in (("peak RSS", j["peak_rss_early_mb"], j["peak_rss_mb"]),
                         ("RSS", j["rss_early_mb"], j["rss_end_mb"])):
    growth = (end - early) / early
    print(f"soak: {what} after {j['rss_early_frames']} frames {early:.1f} MB, at the end "
          f"{end:.1f} MB ({100 * growth:+.2f} %)")
    ok = ok and growth <= 0.05
sys.exit(0 if ok else 1)
EOF
