#!/usr/bin/env bash
# Installs the Debian 12 packages orient needs, and nothing when they are all present.
# `install-deps.sh fuzz` adds clang and its libFuzzer runtime for scripts/fuzz.sh.
set -euo pipefail
packages=(
  g++ cmake make pkg-config
  libeigen3-dev libfmt-dev libsvm-dev liblinear-dev libcli11-dev nlohmann-json3-dev zlib1g-dev
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev
  libopencv-objdetect-dev libopencv-video-dev libopencv-videoio-dev opencv-data
  libgtest-dev libgmock-dev libbenchmark-dev
)
[ "${1:-}" = fuzz ] && packages+=(clang libclang-rt-14-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present" >&2
  exit 0
fi
echo "install-deps: installing ${missing[*]}" >&2
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
