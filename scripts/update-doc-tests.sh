#!/usr/bin/env bash
# usage: scripts/update-doc-tests.sh [BUILD_DIR]
# Rewrites the outputs shown in the checked documents (tests/docs/CMakeLists.txt lists them) with what
# the built wncs prints now, then runs the check. Review the result with `git diff` before committing.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
list=$build/tests/docs/doc_list.txt
[ -f "$list" ] || { echo "update-doc-tests: $list missing: configure and build $build first" >&2; exit 1; }
IFS=';' read -r -a docs < "$list" || true  # (the file has no final newline)
paths=()
for d in "${docs[@]}"; do paths+=("$root/$d"); done
python3 "$root/scripts/doc_tests.py" update --exe "$build/cli/wncs" --work "$build/tests/docs/cram-update" "${paths[@]}"
python3 "$root/scripts/doc_tests.py" check --exe "$build/cli/wncs" --work "$build/tests/docs/cram" "${paths[@]}"
