#!/usr/bin/env bash
# Format every C/C++ source of the tree with .clang-format (the integrator runs this once; see issue 10).
cd "$(dirname "$0")/.." && git ls-files -z '*.c' '*.h' '*.cpp' '*.hpp' '*.ino' | xargs -0 clang-format -i --style=file
