#!/usr/bin/env bash
# The main demo: installs what is missing, builds victor in Release and runs the demo.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)" --target victor-task
build/release/examples/task_cli/victor-task demo "$@"
