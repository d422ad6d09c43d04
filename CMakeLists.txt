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
option(WNCS_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(WNCS_FIRMWARE_TESTS "Run the firmware tests (avr-gcc, simavr, arm-none-eabi-gcc, qemu)" ON)

add_compile_options(-Wall -Wextra -Wpedantic)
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
target_include_directories(wncs_suitesparse SYSTEM INTERFACE ${UMFPACK_INCLUDE_DIR})
target_link_libraries(wncs_suitesparse INTERFACE ${UMFPACK_LIBRARY} ${AMD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY})
find_path(SPECTRA_INCLUDE_DIR Spectra/GenEigsRealShiftSolver.h REQUIRED)
# CSDP (libsdp-dev: the SDP solver of lib/loop's worst-case certificates) has no CMake or pkg-config file.
find_path(CSDP_INCLUDE_DIR csdp/declarations.h REQUIRED)
find_library(CSDP_LIBRARY sdp REQUIRED)
find_package(LAPACK REQUIRED)
add_library(wncs_csdp INTERFACE)
target_include_directories(wncs_csdp SYSTEM INTERFACE ${CSDP_INCLUDE_DIR})
target_link_libraries(wncs_csdp INTERFACE ${CSDP_LIBRARY} ${LAPACK_LIBRARIES} ${CMAKE_DL_LIBS} m)

# The version, from project(VERSION) only: a generated header (wncs/version.hpp) for --version and firmware.
configure_file(cmake/wncs_version.hpp.in ${PROJECT_BINARY_DIR}/generated/wncs/version.hpp @ONLY)
add_library(wncs_version INTERFACE)
target_include_directories(wncs_version INTERFACE ${PROJECT_BINARY_DIR}/generated)

# One library target per lib/ module; dependency arrows point one way: cli -> lib/* -> lib/core.
add_subdirectory(lib/core)
foreach(mod tds approx design discretize sysid runtime sim loop freq codegen firmware capture tune)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/lib/${mod}/CMakeLists.txt)
    add_subdirectory(lib/${mod})
  endif()
endforeach()
add_subdirectory(cli)

if(WNCS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(WNCS_BUILD_BENCH AND NOT WNCS_SANITIZE)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# Install rules, the exported package (find_package(wncs)), pkg-config, completion, man page, .deb.
include(cmake/install.cmake)
include(cmake/docs.cmake)
include(cmake/package.cmake)
