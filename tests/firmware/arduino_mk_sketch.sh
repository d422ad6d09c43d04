#!/bin/sh
# usage: arduino_mk_sketch.sh SKETCH_DIR OBJ_DIR
# Builds a generated UNO sketch with exactly its own generated files, as an arduino-mk user would
# (`make` in the sketch folder, Debian's Arduino core):
# 1. the sketch's own files (.ino, wncs_*.c, src/runtime/*.c) with -Werror added (CPPFLAGS from the
#    environment: the Makefile's += appends to it); the Debian core itself does not compile with -Werror
#    (Print.cpp uses the deprecated prog_char), so
# 2. the full link against Debian's Arduino core with the Makefile as generated; prints avr-size of the .elf.
# Also checks the sketch.yaml names the board's fqbn.
set -e
[ -f /usr/share/arduino/Arduino.mk ] || { echo "arduino-mk not installed: skipped"; exit 77; }
sk=$1; obj=$2
cd "$sk"
name=$(basename "$sk")
[ -f Makefile ] || { echo "no generated Makefile in $sk"; exit 1; }
grep -qx 'default_fqbn: arduino:avr:uno' sketch.yaml || { echo "sketch.yaml: no default_fqbn arduino:avr:uno"; exit 1; }
rm -rf "$obj"
objs="$obj/$name.ino.o"
for f in *.c src/runtime/*.c; do [ -f "$f" ] && objs="$objs $obj/$f.o"; done
CPPFLAGS=-Werror make -s OBJDIR="$obj" $objs
make -s OBJDIR="$obj" > "$obj.log" 2>&1 || { cat "$obj.log"; exit 1; }
avr-size "$obj"/*.elf
echo "sketch $name built with the Arduino core: OK"
