#!/usr/bin/env bash
# usage: gen-manpage.sh WNCS_EXE OUT.1
# The man page wncs(1) from the program's own help: help2man turns `wncs --help` and `wncs --version`
# into the page, and a COMMANDS section adds every command's `--help` verbatim. Run by the build
# (cmake/docs.cmake), so the page always matches the binary.
set -euo pipefail
exe=$1; out=$2
command -v help2man >/dev/null || { echo "gen-manpage: help2man not installed (scripts/install-deps.sh)" >&2; exit 1; }
inc=$(mktemp); trap 'rm -f "$inc"' EXIT
roff() { sed -e 's/\\/\\e/g' -e "s/^\\([.']\\)/\\\\\\&\\1/"; }
{
  echo '[COMMANDS]'
  "$exe" --help | sed -n '/^Commands/,/^$/p' | sed -n 's/^  \([a-z][a-z-]*\( [a-z][a-z-]*\)\?\)  .*/\1/p' |
  while read -r cmd; do
    echo ".SS \"wncs $cmd\""
    echo '.nf'
    # shellcheck disable=SC2086
    "$exe" $cmd --help | roff
    echo '.fi'
  done
  echo '[SEE ALSO]'
  echo 'The documentation in /usr/share/doc/wncs (README.md, docs/*.md) and the examples in /usr/share/doc/wncs/examples.'
} > "$inc"
help2man --no-info --section=1 --name="design control loops over wireless networks with random delay" \
         --include="$inc" --output="$out" "$exe"
