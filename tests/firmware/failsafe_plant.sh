#!/bin/sh
# Run fw_failsafe_plant on the generated UNO plant image with the timeout of its wncs_config.h and the address of
# avr-libc's endless __stop_program loop in the image (where the test sends the firmware to hang it).
# usage: failsafe_plant.sh HARNESS PLANT.elf wncs_config.h AVR_NM
set -eu
timeout=$(sed -n 's/^#define WNCS_LINK_TIMEOUT_MS \([0-9]*\)u.*/\1/p' "$3")
stop=$("$4" "$2" | sed -n 's/^\([0-9a-f]*\) . __stop_program$/\1/p')
[ -n "$timeout" ] && [ -n "$stop" ] || { echo "FAIL: no WNCS_LINK_TIMEOUT_MS in $3 or no __stop_program in $2"; exit 1; }
exec "$1" "$2" "$timeout" "0x$stop"
