#!/bin/sh
# usage: deb_test.sh BUILD_DIR WORK_DIR
# Builds the .deb with cpack from BUILD_DIR's configuration into WORK_DIR, then checks it as Debian sees it:
#  - the control file (dpkg-deb -I): package name, version, Depends with the runtime libraries the binary
#    links to (dpkg-shlibdeps), each an installed Debian package;
#  - the file list (dpkg-deb -c): program, man page, completion, docs, headers, CMake package, pkg-config;
#  - unpacked into a scratch root (dpkg -x), usr/bin/wncs --version runs from there.
set -eu
build=$1; work=$2
rm -rf "$work"; mkdir -p "$work"
(cd "$work" && cpack -G DEB --config "$build/CPackConfig.cmake" -B "$work" > "$work/cpack.log" 2>&1) ||
  { cat "$work/cpack.log"; exit 1; }
deb=$(ls "$work"/wncs_*.deb)
dpkg-deb -I "$deb" control > "$work/control"
cat "$work/control"
grep -q '^Package: wncs$' "$work/control" || { echo "bad Package"; exit 1; }
grep -q '^Version: [0-9]' "$work/control" || { echo "bad Version"; exit 1; }
depends=$(sed -n 's/^Depends: //p' "$work/control")
[ -n "$depends" ] || { echo "no Depends"; exit 1; }
for lib in libc6 libstdc++6 libboost-program-options libfmt libnlopt; do  # (lib/tds no longer needs UMFPACK: its shift-invert solves one n x n LU)
  echo "$depends" | grep -q "$lib" || { echo "Depends lacks $lib"; exit 1; }
done
# every Depends entry names a package Debian knows: installed here (the build linked to it), or one the archive
# has (dpkg-shlibdeps may name the metapackage of an alternative, e.g. libopenblas0 for OpenBLAS's liblapack.so.3
# when only libopenblas0-pthread is installed)
echo "$depends" | tr ',' '\n' | sed 's/(.*//; s/|.*//; s/ //g' | while read -r p; do
  [ -z "$p" ] && continue
  dpkg-query -W -f='${Status}\n' "$p" 2>/dev/null | grep -q 'install ok installed' \
    || apt-cache show "$p" > /dev/null 2>&1 || { echo "Depends: $p not a Debian package here"; exit 1; }
done
dpkg-deb -c "$deb" | awk '{print $NF}' > "$work/files"
grep -q '^./usr/share/man/man1/wncs.1' "$work/files" || { echo "the .deb lacks the man page"; exit 1; }
for f in ./usr/bin/wncs ./usr/share/bash-completion/completions/wncs \
         ./usr/share/doc/wncs/README.md ./usr/share/doc/wncs/LICENSE ./usr/share/doc/wncs/examples/paper.toml \
         ./usr/include/wncs/tds/crossing.hpp; do
  grep -qxF "$f" "$work/files" || { echo "the .deb lacks $f"; exit 1; }
done
for re in '^./usr/lib/([a-z0-9_-]+/)?cmake/wncs/wncsConfig.cmake$' '^./usr/lib/([a-z0-9_-]+/)?pkgconfig/wncs.pc$' \
          '^./usr/lib/([a-z0-9_-]+/)?libwncs_tds.a$'; do
  grep -qE "$re" "$work/files" || { echo "the .deb has no file matching $re"; exit 1; }
done
root=$work/root
dpkg -x "$deb" "$root"
"$root/usr/bin/wncs" --version
# The Python module, when the build has it: in the interpreter's site directory, and it imports from there.
if [ -f "$build/python/wncs/__init__.py" ]; then
  site=$(grep -E '^./usr/lib/python3[^/]*/dist-packages/wncs/__init__.py$' "$work/files" | sed 's|^\./||; s|/wncs/__init__.py$||')
  [ -n "$site" ] || { echo "the .deb lacks the python module wncs"; exit 1; }
  grep -qE "^./$site/wncs/_wncs[^/]*\.so$" "$work/files" || { echo "the .deb lacks wncs/_wncs*.so"; exit 1; }
  PYTHONPATH="$root/$site" /usr/bin/python3 -c "import wncs; print(wncs.tds.critical_delay(wncs.System.paper()).tau_crit)"
fi
echo "deb: control, files, wncs --version from the unpacked root: OK"
