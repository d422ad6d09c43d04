#!/usr/bin/env bash
# Quick start: install the dependencies, build wncs, and run the stability analysis of the paper's
# system (the built-in default): its critical delay and the rightmost roots at t_d = 0.2 s.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build --target wncs -j"$(nproc)"
echo
echo "== wncs analyze tcrit   (critical delay of DDE (16), paper: 0.369 s)"
./build/cli/wncs analyze tcrit
echo
echo "== wncs analyze roots --tau 0.2   (4 rightmost characteristic roots)"
./build/cli/wncs analyze roots --tau 0.2
