#!/bin/sh
# usage: arduino_mk_sketch.sh SKETCH_DIR OBJ_DIR
# 1. the sketch's own files (.ino, wncs_*.c, src/runtime/*.c) through arduino-mk with -Wall -Wextra -Werror;
# 2. the full link against Debian's Arduino core; prints avr-size of the .elf.
set -e
[ -f /usr/share/arduino/Arduino.mk ] || { echo "arduino-mk not installed: skipped"; exit 77; }
sk=$1; obj=$2; mk=$(dirname "$0")/arduino_mk.mk
mk=$(cd "$(dirname "$mk")" && pwd)/$(basename "$mk")
cd "$sk"
name=$(basename "$sk")
rm -rf "$obj"
objs="$obj/$name.ino.o"
for f in *.c src/runtime/*.c; do [ -f "$f" ] && objs="$objs $obj/$f.o"; done
make -s -f "$mk" OBJDIR="$obj" WNCS_WERROR=1 $objs
make -s -f "$mk" OBJDIR="$obj" > "$obj.log" 2>&1 || { cat "$obj.log"; exit 1; }
avr-size "$obj"/*.elf
echo "sketch $name built with the Arduino core: OK"
