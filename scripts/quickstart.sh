#!/usr/bin/env bash
# Quick start: install the dependencies, build wncs, and run the stability analysis of the paper's
# system (the built-in default): its critical delay and the rightmost roots at t_d = 0.2 s.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
# Ninja, as scripts/test.sh configures the same build folder: either script may run first.
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build --target wncs -j"$(nproc)"
echo
echo "== wncs analyze tcrit   (critical delay of the loop as built; DDE (16) as printed and the sampled loop beside it)"
./build/cli/wncs analyze tcrit
echo
echo "== wncs analyze roots --tau 0.2   (4 rightmost characteristic roots)"
./build/cli/wncs analyze roots --tau 0.2
