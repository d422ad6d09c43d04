#!/usr/bin/env bash
# usage: scripts/format.sh [--check]
# Format every tracked C/C++ source of the tree with .clang-format; with --check, change nothing and fail (exit 1,
# the differences on stderr) when a file differs from it (scripts/test.sh runs the check first).
# Left alone: the C sources that codegen copies byte for byte into the generated sketches (lib/runtime/src,
# lib/runtime/include, lib/codegen/templates; docs/codegen.md lists their sizes, and their hand layout is what a
# firmware reader sees).
set -euo pipefail
cd "$(dirname "$0")/.."
mode=(-i)
if [ "${1:-}" = "--check" ]; then
  mode=(--dry-run -Werror)
elif [ $# -gt 0 ]; then
  echo "usage: scripts/format.sh [--check]" >&2
  exit 2
fi
git ls-files -z '*.c' '*.h' '*.cpp' '*.hpp' '*.ino' \
  ':!lib/runtime/src' ':!lib/runtime/include' ':!lib/codegen/templates' | xargs -0 clang-format "${mode[@]}" --style=file
