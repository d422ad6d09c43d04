# Build a generated UNO sketch through Debian's Arduino core with arduino-mk (used by
# arduino_mk_sketch.sh). WNCS_WERROR=1 adds -Werror (for the sketch's own files; the Debian core itself
# does not compile with -Werror: Print.cpp uses the deprecated prog_char).
ARDUINO_DIR = /usr/share/arduino
BOARD_TAG = uno
ARDUINO_LIBS =
LOCAL_C_SRCS = $(wildcard *.c) $(wildcard src/runtime/*.c)
CPPFLAGS += -Wall -Wextra -DDECIMAL_DIG=__DECIMAL_DIG__ -Isrc/runtime
ifdef WNCS_WERROR
CPPFLAGS += -Werror
endif
include /usr/share/arduino/Arduino.mk
