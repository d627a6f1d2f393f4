#!/usr/bin/env bash
# Installs what is missing, builds orient and runs its demo on an embedded default scene.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake -S . -B build/release -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build/release -j"$(nproc)" --target orient-cli
build/release/apps/orient-cli/orient-cli demo --out demo-out "$@"
