#!/usr/bin/env bash
# The main demo (paper §5): installs what is missing, builds victor in Release, then generates the
# motion-level videos, trains the VICtoR reward model on them, trains PPO on "open the drawer then move
# the blue block to the drawer" with the victor, sparse and victor-oracle rewards, prints the three
# success rates and writes the potential-curve and learning-curve PNGs to victor-demo/. Extra arguments go to the demo.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)" --target victor-toyworld
build/release/examples/toy_world/victor-toyworld demo "$@"
