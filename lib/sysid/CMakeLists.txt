# lib/sysid: first-order (+ dead time) identification from logged input/output data, fitted with NLopt
# by simulating the model exactly on the data's held input (paper section 2, eq. (1) and (2)).
file(GLOB sysid_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(wncs_sysid ${sysid_sources})
target_include_directories(wncs_sysid PUBLIC include)
target_link_libraries(wncs_sysid PUBLIC wncs_core Eigen3::Eigen PRIVATE wncs_discretize NLopt::nlopt fmt::fmt)

# The generator of examples/motor-step.csv (fixed seed, depends on nothing but the C++ library):
#   cmake --build build --target wncs_gen_motor_log && build/lib/sysid/wncs_gen_motor_log > examples/motor-step.csv
# tests/sysid_test.cpp checks that the committed file is exactly what it generates.
add_executable(wncs_gen_motor_log ${PROJECT_SOURCE_DIR}/examples/tools/gen_motor_log.cpp)
target_include_directories(wncs_gen_motor_log PRIVATE ${PROJECT_SOURCE_DIR}/examples/tools)
