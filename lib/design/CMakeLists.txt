# lib/design: the one typed design (system, predictor, set-point, network model) every library below the
# CLI takes, built once from the system file and the flags; and the network model's delay specs.
add_library(wncs_design src/design.cpp src/network_spec.cpp src/plausible.cpp)
target_include_directories(wncs_design PUBLIC include)
target_link_libraries(wncs_design PUBLIC wncs_approx wncs_core PRIVATE fmt::fmt)
