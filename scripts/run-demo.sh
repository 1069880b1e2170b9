#!/usr/bin/env bash
# The main job: installs what is missing, builds, and runs the full capture pipeline on the built-in
# synthetic scene into ./pif-demo. After it the CLI is at build/pif.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build build --parallel "$(nproc)" --target pif
./build/pif run --out pif-demo "$@"
