#!/usr/bin/env bash
# Install the dependencies, check the formatting, build everything, and run the whole test suite twice: a Release
# build (GCC, with the firmware tests on simulated hardware and the install/.deb checks) and an ASan+UBSan build
# (Clang) of the host tests, then fuzz the parsers. docs/ci.md gives what each stage costs and why it is so.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
jobs=$(nproc)
start=$SECONDS
stage() { echo "== $1 (at $((SECONDS - start)) s)" >&2; }

stage "Format check (clang-format --dry-run -Werror; scripts/format.sh formats)"
bash scripts/format.sh --check

stage "Release build and tests"
# The benchmarks (bench/, Google Benchmark) are off (the default): they are measured by hand, docs/benchmarks.md
# gives each command. The firmware tests are off by default too (they need the AVR and ARM toolchains): CI runs them.
# The Python module (python/) is built and its pytest suite run here, for Debian's /usr/bin/python3 (the one
# python3-numpy and python3-pybind11 are for, whatever python3 comes first on PATH). Both stages are unity builds
# with precompiled headers (WNCS_UNITY, WNCS_PCH: the defaults without a compiler launcher, named here so that a
# CMAKE_CXX_COMPILER_LAUNCHER in the environment does not turn them off): the build's CPU is mostly parsing and
# instantiating the same headers in every source (docs/ci.md).
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DWNCS_UNITY=ON -DWNCS_PCH=ON \
      -DWNCS_FIRMWARE_TESTS=ON -DWNCS_BUILD_PYTHON=ON \
      -DPython3_EXECUTABLE=/usr/bin/python3 >/dev/null
cmake --build build -j"$jobs"
ctest --test-dir build --output-on-failure -j"$jobs"

stage "Sanitizer build (ASan+UBSan, Clang) and tests"
# Clang, because it compiles the Eigen-heavy sources with the sanitizers about 1.5 times faster than GCC; the
# Release stage above is the GCC build. Line tables are enough for the sanitizers' stack traces and compile much
# faster than full debug information. Only what the host tests run is built (the wncs_host_tests target: the
# program, the test programs and the fuzzer), not the man page, the completion or the example tools.
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DWNCS_SANITIZE=ON -DWNCS_UNITY=ON -DWNCS_PCH=ON \
      -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
      -DCMAKE_CXX_FLAGS_DEBUG="-O1 -gline-tables-only" -DCMAKE_C_FLAGS_DEBUG="-O1 -gline-tables-only" >/dev/null
cmake --build build-asan -j"$jobs" --target wncs_host_tests
# The Monte Carlo and long-solver numerics checks below run in the Release stage only: under the sanitizers they
# took most of the stage's test time (the doc transcripts, the near-boundary GMRES test, four Monte Carlo
# comparisons), and the library code they run is run under the sanitizers by the faster loop, tune and CLI tests
# (docs/ci.md).
release_only='^(docs\.|Jump_Cost\.|Jump_Bursty\.MatrixFreeSpectralRadiusEqualsTheDenseMarkovForm|Jump_Startup\.StartWaitEqualsTheFirstDriveTickOfSimulate|TunePi_CostWeight\.|Jump_EventLoop\.)'
LSAN_OPTIONS=suppressions=$PWD/tests/lsan.supp:print_suppressions=0 ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-asan --output-on-failure -j"$jobs" -E "$release_only"

stage "Parser fuzzing under ASan+UBSan (tests/fuzz, 30 s)"
# Five targets (system file, sysid CSV, event log, delay trace, delay spec) share 30 s; a fresh seed
# each run (printed, so a failure can be replayed with --seed).
seed=${WNCS_FUZZ_SEED:-$(date +%s)}
LSAN_OPTIONS=suppressions=$PWD/tests/lsan.supp:print_suppressions=0 ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  build-asan/tests/fuzz/wncs_fuzz --target all --seconds 30 --seed "$seed" \
  || { echo "== FUZZ: a finding above; replay it with WNCS_FUZZ_SEED=$seed" >&2; exit 1; }
stage "done"
