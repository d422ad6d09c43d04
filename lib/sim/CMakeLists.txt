# lib/sim: the testbed of Fig. 6 in software: network, plant node, the lib/runtime controller,
# closed-loop simulation, Monte Carlo over threads, metrics (the sampled-loop margin is in lib/loop).
file(GLOB sim_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(wncs_sim ${sim_sources})
target_include_directories(wncs_sim PUBLIC include)
target_link_libraries(wncs_sim PUBLIC wncs_runtime_adaptor wncs_design wncs_runtime wncs_discretize wncs_approx wncs_core Threads::Threads
                               PRIVATE Eigen3::Eigen fmt::fmt)
