#!/usr/bin/env bash
# Install everything wncs needs from Debian 12 packages (run as root). Idempotent: when every package
# is already there it does nothing, so the other scripts can call it unconditionally.
set -euo pipefail

packages=(
  # build
  cmake ninja-build g++ make pkg-config git clang-format   # ninja: scripts/test.sh; clang-format: its format check (scripts/format.sh)
  clang libclang-rt-14-dev   # the sanitizer stage of scripts/test.sh (Clang builds it faster than GCC; the ASan/UBSan runtimes)
  # numerics and CLI
  libeigen3-dev libsuitesparse-dev libspectra-dev libnlopt-dev libnlopt-cxx-dev
  libsdp-dev   # CSDP: the SDP solver of analyze loop --delay bounded (docs/analysis.md)
  libboost-dev libboost-program-options-dev libfmt-dev libtomlplusplus-dev nlohmann-json3-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # plots
  gnuplot-nox
  # man page (help2man from --help), doc transcript tests (cram; jq in the documented commands), the .deb's Depends (dpkg-shlibdeps)
  help2man python3 python3-cram dpkg-dev jq
  # firmware: AVR (UNO) and Cortex-M3 (DUE) toolchains, simulators, Arduino core
  gcc-avr avr-libc binutils-avr simavr libsimavr-dev libelf-dev
  gcc-arm-none-eabi libnewlib-arm-none-eabi binutils-arm-none-eabi qemu-system-arm
  arduino-core-avr arduino-mk
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present" >&2
  exit 0
fi
if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps: missing packages (${missing[*]}); run as root (sudo $0)" >&2
  exit 1
fi
echo "install-deps: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
apt-get update -q >&2
apt-get install -y -q --no-install-recommends "${missing[@]}" >&2
