#!/usr/bin/env bash
# Install the dependencies, build everything, and run the whole test suite twice: a Release build
# (with the firmware tests on simulated hardware) and an ASan+UBSan build of the host tests.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
jobs=$(nproc)
start=$SECONDS
stage() { echo "== $1 (at $((SECONDS - start)) s)" >&2; }

stage "Release build and tests"
# The benchmarks (bench/, Google Benchmark) are not built here: they are measured by hand (docs/benchmarks.md
# gives each command), and leaving their seven programs out keeps .ci/run inside its 25 min budget (docs/ci.md).
# The Python module (python/) is built and its pytest suite run here, for Debian's /usr/bin/python3 (the one
# python3-numpy and python3-pybind11 are for, whatever python3 comes first on PATH).
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DWNCS_BUILD_BENCH=OFF -DWNCS_BUILD_PYTHON=ON \
      -DPython3_EXECUTABLE=/usr/bin/python3 >/dev/null
cmake --build build -j"$jobs"
ctest --test-dir build --output-on-failure -j"$jobs"

stage "Sanitizer build (ASan+UBSan, Clang) and tests"
# Clang, because it compiles the Eigen-heavy sources with the sanitizers about 1.5 times faster than GCC
# (lib/tds roots.cpp: 45 s vs 69 s of CPU), which keeps .ci/run inside its 25 min budget; the Release stage
# above is the GCC build. Line tables are enough for the sanitizers' stack traces and compile much faster
# than full debug information.
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug -DWNCS_SANITIZE=ON -DWNCS_BUILD_BENCH=OFF \
      -DWNCS_FIRMWARE_TESTS=OFF -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
      -DCMAKE_CXX_FLAGS_DEBUG="-O1 -gline-tables-only" -DCMAKE_C_FLAGS_DEBUG="-O1 -gline-tables-only" >/dev/null
cmake --build build-asan -j"$jobs"
# The Monte Carlo and long-solver numerics checks below run in the Release stage only: under the sanitizers they
# took 196 s of the stage's 259 s (docs transcripts 100 s, the near-boundary GMRES test 41 s, four Monte Carlo
# comparisons 42 s), and the library code they run is run under the sanitizers by the faster loop, tune and
# CLI tests (docs/ci.md).
release_only='^(docs\.transcripts_match_the_program|Jump_Cost\.|Jump_Bursty\.MatrixFreeSpectralRadiusEqualsTheDenseMarkovForm|Jump_Startup\.StartWaitEqualsTheFirstDriveTickOfSimulate|TunePi_CostWeight\.|Jump_EventLoop\.)'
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
