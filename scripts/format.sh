#!/usr/bin/env bash
# Format every C/C++ source of the tree with .clang-format. Left alone: the C sources that codegen copies
# byte for byte into the generated sketches (lib/runtime/src, lib/runtime/include, lib/codegen/templates;
# docs/codegen.md lists their sizes, and their hand layout is what a firmware reader sees).
cd "$(dirname "$0")/.." && git ls-files -z '*.c' '*.h' '*.cpp' '*.hpp' '*.ino' \
  ':!lib/runtime/src' ':!lib/runtime/include' ':!lib/codegen/templates' | xargs -0 clang-format -i --style=file
