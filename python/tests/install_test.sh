#!/bin/sh
# usage: install_test.sh BUILD_DIR WORK_DIR PYTHON SITE_DIR
# `cmake --install` of the python component into a scratch prefix, then the README's line run by PYTHON from
# there (nothing of the build tree on its path): the installed package imports and answers.
set -eu
build=$1; work=$2; python=$3; site=$4
rm -rf "$work"; mkdir -p "$work"
cmake --install "$build" --component python --prefix "$work/prefix" > "$work/install.log"
for f in __init__.py __init__.pyi tds.pyi sim.pyi py.typed; do
  [ -f "$work/prefix/$site/wncs/$f" ] || { echo "not installed: $site/wncs/$f"; exit 1; }
done
cd "$work"
out=$(PYTHONPATH="$work/prefix/$site" "$python" -c "import wncs; print(wncs.tds.critical_delay(wncs.System.paper()))")
echo "$out"
# the loop as built, Kp + (Ki/T)/s: 0.2094 s (DDE (16) as printed would give 0.3657 s)
case "$out" in CriticalDelay\(tau_crit=0.209*) ;; *) echo "unexpected output"; exit 1 ;; esac
where=$(PYTHONPATH="$work/prefix/$site" "$python" -c "import wncs; print(wncs.__file__)")
case "$where" in "$work/prefix/$site/wncs/__init__.py") ;; *) echo "imported from $where"; exit 1 ;; esac
echo "install: the python component imports from $site: OK"
