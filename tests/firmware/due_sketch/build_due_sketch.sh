#!/bin/sh
# usage: build_due_sketch.sh SKETCH_DIR OUT_DIR
# Builds a generated DUE sketch folder the way the Arduino IDE would (the .ino as C++, the .c files as
# GNU C11, for the Cortex-M3) against the stub of the SAM core's API in this folder (Arduino.h), with
# -Wall -Wextra -Werror, and links it. Prints arm-none-eabi-size of the result.
set -e
here=$(cd "$(dirname "$0")" && pwd)
sk=$1; out=$2
command -v arm-none-eabi-gcc >/dev/null || { echo "arm-none-eabi-gcc not installed: skipped"; exit 77; }
rm -rf "$out"; mkdir -p "$out"
flags="-mcpu=cortex-m3 -mthumb -Os -Wall -Wextra -Werror -ffunction-sections -fdata-sections"
cxx="arm-none-eabi-g++ $flags -std=gnu++11 -fno-exceptions -fno-rtti -I$here -I$sk"
name=$(basename "$sk")
$cxx -x c++ -c "$sk/$name.ino" -o "$out/$name.ino.o"
$cxx -c "$here/arduino_sam_stub.cpp" -o "$out/arduino_sam_stub.o"
for f in "$sk"/*.c "$sk"/src/runtime/*.c; do
  [ -f "$f" ] || continue
  arm-none-eabi-gcc $flags -std=gnu11 -I"$sk" -I"$sk/src/runtime" -c "$f" -o "$out/$(basename "$f").o"
done
arm-none-eabi-gcc $flags -o "$out/$name.elf" "$out"/*.o --specs=nano.specs --specs=nosys.specs -Wl,--gc-sections -lm
arm-none-eabi-size "$out/$name.elf"
echo "sketch $name built for the DUE against the SAM core API stub: OK"
