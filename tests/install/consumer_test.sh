#!/bin/sh
# usage: consumer_test.sh BUILD_DIR SOURCE_DIR WORK_DIR
# Installs the build into WORK_DIR/prefix, then from that prefix only:
#  - wncs --version runs, the man page and the bash completion are there (and the completion completes);
#  - examples/consumer builds with find_package(wncs) + wncs::tds and its t_crit equals the closed form;
#  - the same program builds with `pkg-config --cflags --libs wncs`.
set -eu
build=$1; src=$2; work=$3
rm -rf "$work"; mkdir -p "$work"
prefix=$work/prefix
cmake --install "$build" --prefix "$prefix" > "$work/install.log"
"$prefix/bin/wncs" --version | grep -q '^wncs [0-9]' || { echo "installed wncs --version failed"; exit 1; }
test -f "$prefix/share/man/man1/wncs.1" || { echo "no man page"; exit 1; }
test -f "$prefix/share/doc/wncs/LICENSE" -a -f "$prefix/share/doc/wncs/examples/paper.toml" || { echo "docs/examples missing"; exit 1; }
comp=$prefix/share/bash-completion/completions/wncs
test -f "$comp" || { echo "no bash completion"; exit 1; }
got=$(bash -c ". '$comp'; COMP_WORDS=(wncs analyze tcrit --max); COMP_CWORD=3; _wncs; echo \${COMPREPLY[*]}")
[ "$got" = "--max-tau" ] || { echo "completion of 'wncs analyze tcrit --max': '$got'"; exit 1; }
test -f "$prefix/include/wncs/tds/crossing.hpp" || { echo "headers not installed"; exit 1; }
# The exported package names the libraries it needs, never a file of the machine that built it.
targets=$(find "$prefix" -name 'wncsTargets*.cmake')
[ -n "$targets" ] || { echo "no wncsTargets.cmake installed"; exit 1; }
# shellcheck disable=SC2086
if grep -nE '(LINK_LIBRARIES|LOCATION[A-Z_]*) "([^"]*;)?/' $targets; then
  echo "the exported CMake package links absolute library paths (above)"; exit 1
fi
echo "install tree: wncs --version, man page, completion, headers, relocatable CMake package: OK"

cmake -S "$src/examples/consumer" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release > "$work/consumer.log" 2>&1 ||
  { cat "$work/consumer.log"; exit 1; }
cmake --build "$work/consumer" >> "$work/consumer.log" 2>&1 || { cat "$work/consumer.log"; exit 1; }
"$work/consumer/tcrit"
echo "find_package(wncs) consumer: OK"

flags=$(PKG_CONFIG_PATH="$prefix/lib/pkgconfig" pkg-config --cflags --libs wncs)
# shellcheck disable=SC2086
c++ -std=c++20 -O1 -o "$work/tcrit_pc" "$src/examples/consumer/tcrit.cpp" $flags
"$work/tcrit_pc"
echo "pkg-config consumer: OK"
