# Seeded mutation fuzzer of the parsers (tests/fuzz/fuzz_parsers.cpp). scripts/test.sh runs it for a
# bounded time in the ASan+UBSan build; `ctest -R fuzz_parsers_smoke` runs a short pass in any build.
add_executable(wncs_fuzz fuzz_parsers.cpp)
target_link_libraries(wncs_fuzz PRIVATE wncs_core wncs_sim wncs_sysid wncs_approx)
target_compile_definitions(wncs_fuzz PRIVATE WNCS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME fuzz_parsers_smoke COMMAND wncs_fuzz --target all --seconds 5 --seed 1)
