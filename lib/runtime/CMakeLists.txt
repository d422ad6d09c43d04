# lib/runtime: the embedded controller (delay estimator, Smith predictors, PI) and the plant node's
# identification drive (ident.h: step or PRBS) in portable C99.
# The same sources are compiled here for the simulator and by lib/codegen for the boards.
add_library(wncs_runtime src/estimator.c src/controller.c src/ident.c)
set_target_properties(wncs_runtime PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_include_directories(wncs_runtime PUBLIC include)
if(NOT MSVC)
  target_link_libraries(wncs_runtime PUBLIC m)
endif()

# The host <-> runtime bridge (C++, host only; not copied into the firmware): a Design as the runtime's
# configuration and tau table (adaptor/include/wncs/runtime/adaptor.hpp).
add_library(wncs_runtime_adaptor adaptor/adaptor.cpp)
target_include_directories(wncs_runtime_adaptor PUBLIC adaptor/include)
target_link_libraries(wncs_runtime_adaptor PUBLIC wncs_runtime wncs_design wncs_discretize wncs_core PRIVATE fmt::fmt)
