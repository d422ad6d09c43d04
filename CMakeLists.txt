cmake_minimum_required(VERSION 3.25)
project(wncs VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(WNCS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(WNCS_BUILD_TESTS "Build the GoogleTest suite" ON)
# Off by default, as a packager expects (they need Google Benchmark, or the AVR and ARM toolchains and simulators):
# scripts/test.sh turns the firmware tests on for CI; docs/benchmarks.md builds the benchmarks by hand.
option(WNCS_BUILD_BENCH "Build the Google Benchmark programs (bench/)" OFF)
option(WNCS_FIRMWARE_TESTS "Build and run the firmware tests (avr-gcc, simavr, arm-none-eabi-gcc, qemu)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)

# Precompiled headers: a test source spends much of its compile time on the same heavy headers (cli_main_test.cpp:
# 6.7 s of CPU at -O3 without, 3.6 s with; cli_hardening_test.cpp 25.3 s and 16.3 s), but building the precompiled
# header costs about 15 s of CPU itself (docs/ci.md). So with GCC, which accepts one precompiled header for targets
# whose include folders and unrelated macros differ (-Winvalid-pch says so if not), every library and the CLI
# reuse wncs_pch's and every test program reuses wncs_test_support's: two in all. With another compiler (Clang,
# which refuses a precompiled header built with other macros) a target gets its own when it has 3 or more C++
# sources. Targets with C sources (lib/runtime, lib/codegen) go without. Off by default under a compiler launcher such as ccache, which caches nothing that uses a precompiled
# header unless told to be sloppy about it: there the cache is the faster path.
if(CMAKE_CXX_COMPILER_LAUNCHER)
  set(wncs_pch_default OFF)
else()
  set(wncs_pch_default ON)
endif()
option(WNCS_PCH "Precompile the common heavy headers (Eigen, fmt, the standard library; GoogleTest in the tests)"
       ${wncs_pch_default})
# Unity builds: each target's sources are compiled in batches of up to 8 as one translation unit. The compile is
# mostly the front end (parsing the same headers, instantiating the same Eigen and fmt templates in each file:
# cli/cmd_analyze_loop.cpp takes 16.4 s of CPU at -O3, 15.6 s at -O1, 12.3 s at -O0), so a batch pays for them
# once; docs/ci.md gives the measured build times. Off by default under a compiler launcher such as ccache (an
# edited file would recompile its whole batch), like the precompiled headers. The rule a unity build
# imposes: names at file scope, also in anonymous namespaces, differ between the sources of one target (a source
# that cannot follow it is marked SKIP_UNITY_BUILD_INCLUSION, with the reason).
option(WNCS_UNITY "Compile each target's sources in batches (a unity build: about half the CPU of a full build)"
       ${wncs_pch_default})
if(WNCS_UNITY)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
endif()
# wncs_precompile(TARGET OWNER [HEADER...]): TARGET's C++ sources get the common headers and the given ones
# (<name> or "file") precompiled. GCC: OWNER builds them and any other TARGET reuses OWNER's. Other compilers:
# TARGET builds its own if it has 3 or more C++ sources.
function(wncs_precompile target owner)
  if(NOT WNCS_PCH)
    return()
  endif()
  get_target_property(sources ${target} SOURCES)
  if(NOT target STREQUAL owner AND sources MATCHES "\\.c(;|$)")
    return()  # (a C source: REUSE_FROM would look for the owner's C header, which has none)
  endif()
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    if(NOT target STREQUAL owner)
      target_precompile_headers(${target} REUSE_FROM ${owner})
      return()
    endif()
  else()
    list(FILTER sources INCLUDE REGEX "\\.(cpp|cc|cxx)$")
    list(LENGTH sources n)
    if(n LESS 3)
      return()
    endif()
  endif()
  set(headers)
  foreach(h <Eigen/Dense> <fmt/format.h> <algorithm> <cmath> <complex> <functional> <optional> <string> <vector>
            ${ARGN})
    list(APPEND headers "$<$<COMPILE_LANGUAGE:CXX>:${h}>")
  endforeach()
  string(REPLACE ">>" "$<ANGLE-R>>" headers "${headers}")
  target_precompile_headers(${target} PRIVATE ${headers})
endfunction()
if(WNCS_SANITIZE)
  # float-cast-overflow: a double out of an integer's range cast to it (e.g. a huge count or horizon) is UB;
  # it is not part of -fsanitize=undefined in Clang, so it is named.
  # Left out of -fsanitize=undefined: alignment, null, object-size, pointer-overflow and vptr. They instrument
  # every Eigen load and pointer step and tripled the build of the heaviest file (lib/tds roots.cpp: 177 s of
  # CPU with them, 62 s without, GCC 12 -O1); ASan already reports the bad accesses they would (a null or
  # out-of-bounds load, a faulting misaligned SSE load), and the code has few virtual calls for vptr to check.
  set(WNCS_UBSAN_SKIP alignment,null,object-size,pointer-overflow,vptr)
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-sanitize=${WNCS_UBSAN_SKIP}
                      -fno-omit-frame-pointer -fno-sanitize-recover=undefined,float-cast-overflow)
  # GCC 12 reports -Wmaybe-uninitialized false positives inside libstdc++'s <regex> and <functional> once the
  # sanitizers instrument them (GCC's manual warns of this); the Release build keeps the warning on.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
  add_link_options(-fsanitize=address,undefined,float-cast-overflow -fno-sanitize=${WNCS_UBSAN_SKIP})
endif()

# The Python module `wncs` (python/, docs/python.md): built for Debian's interpreter (/usr/bin/python3: its
# python3-numpy, python3-pybind11), not the first python3 on PATH (a pyenv or venv one may lack numpy). ON by
# default when pybind11 and numpy are there (never with the sanitizers: python would need their runtime).
set(wncs_python_default OFF)
if(NOT WNCS_SANITIZE)
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "the Python interpreter the wncs module is built for")
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.6 CONFIG QUIET)
  if(Python3_FOUND AND pybind11_FOUND)
    execute_process(COMMAND ${Python3_EXECUTABLE} -c "import numpy" RESULT_VARIABLE wncs_numpy_rc OUTPUT_QUIET
                    ERROR_QUIET)
    if(wncs_numpy_rc EQUAL 0)
      set(wncs_python_default ON)
    endif()
  endif()
endif()
option(WNCS_BUILD_PYTHON "Build the Python module wncs (pybind11, numpy)" ${wncs_python_default})
if(WNCS_BUILD_PYTHON AND NOT wncs_python_default)
  message(FATAL_ERROR "WNCS_BUILD_PYTHON needs pybind11 and numpy for ${Python3_EXECUTABLE}, and no WNCS_SANITIZE")
endif()
if(WNCS_BUILD_PYTHON)
  # The module is a shared object, so the libraries it links need position-independent code. Every object gets
  # -fPIC (not only those libraries): GCC refuses a precompiled header built with other -fpic/-fpie settings than
  # its user's, and the CLI and the test programs reuse the libraries' and the test helpers' headers.
  add_compile_options(-fPIC)
endif()

find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
find_package(fmt REQUIRED)
find_package(NLopt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
# SuiteSparse (UMFPACK sparse LU) has no CMake config in Debian 12: find it directly.
find_path(UMFPACK_INCLUDE_DIR umfpack.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(UMFPACK_LIBRARY umfpack REQUIRED)
find_library(AMD_LIBRARY amd REQUIRED)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)
add_library(wncs_suitesparse INTERFACE)
# wncs_link_system(TARGET LIBRARY...): TARGET (an INTERFACE library) links the found library files in the build,
# and in the exported package (find_package(wncs)) the same libraries by name, so the package holds no absolute
# path of this machine and the consumer's linker finds them on its own system (tests/install checks it).
function(wncs_link_system target)
  foreach(lib ${ARGN})
    get_filename_component(name ${lib} NAME_WE)
    string(REGEX REPLACE "^lib" "" name ${name})
    target_link_libraries(${target} INTERFACE $<BUILD_INTERFACE:${lib}> $<INSTALL_INTERFACE:${name}>)
  endforeach()
endfunction()
target_include_directories(wncs_suitesparse SYSTEM INTERFACE $<BUILD_INTERFACE:${UMFPACK_INCLUDE_DIR}>)
wncs_link_system(wncs_suitesparse ${UMFPACK_LIBRARY} ${AMD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY})
find_path(SPECTRA_INCLUDE_DIR Spectra/GenEigsRealShiftSolver.h REQUIRED)
# CSDP (libsdp-dev: the SDP solver of lib/loop's worst-case certificates) has no CMake or pkg-config file.
find_path(CSDP_INCLUDE_DIR csdp/declarations.h REQUIRED)
find_library(CSDP_LIBRARY sdp REQUIRED)
find_package(LAPACK REQUIRED)
add_library(wncs_csdp INTERFACE)
target_include_directories(wncs_csdp SYSTEM INTERFACE $<BUILD_INTERFACE:${CSDP_INCLUDE_DIR}>)
wncs_link_system(wncs_csdp ${CSDP_LIBRARY} ${LAPACK_LIBRARIES})
target_link_libraries(wncs_csdp INTERFACE ${CMAKE_DL_LIBS} m)

# The version, from project(VERSION) only: a generated header (wncs/version.hpp) for --version and firmware.
configure_file(cmake/wncs_version.hpp.in ${PROJECT_BINARY_DIR}/generated/wncs/version.hpp @ONLY)
add_library(wncs_version INTERFACE)
target_include_directories(wncs_version INTERFACE ${PROJECT_BINARY_DIR}/generated)

# The owner of the libraries' and the CLI's precompiled header under GCC: compiled with only the macros and include
# folders every library has (fmt's and Eigen's), since GCC refuses a header built with a macro the user lacks.
add_library(wncs_pch OBJECT cmake/pch.cpp)
target_link_libraries(wncs_pch PRIVATE fmt::fmt Eigen3::Eigen)
wncs_precompile(wncs_pch wncs_pch)

# The modules, in the one place they are listed: lib/<module> defines the library wncs_<module>; dependency
# arrows point one way (cli -> lib/* -> lib/core), and a module comes after the modules it links. The CLI links
# them all; cmake/install.cmake installs and exports every wncs_* library target defined under lib/; the tests
# link tests/<module>_*_test.cpp with wncs_<module> (tests/CMakeLists.txt).
set(WNCS_MODULES core tds approx design discretize sysid runtime sim loop freq codegen firmware capture tune)
foreach(mod ${WNCS_MODULES})
  add_subdirectory(lib/${mod})
  wncs_precompile(wncs_${mod} wncs_pch)
endforeach()
add_subdirectory(cli)

if(WNCS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(WNCS_BUILD_PYTHON)
  add_subdirectory(python)  # its pytest suite is a ctest when WNCS_BUILD_TESTS
endif()
if(WNCS_BUILD_BENCH AND NOT WNCS_SANITIZE)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# Install rules, the exported package (find_package(wncs)), pkg-config, completion, man page, .deb.
include(cmake/install.cmake)
include(cmake/docs.cmake)
include(cmake/package.cmake)
