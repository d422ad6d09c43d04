# lib/tune: PI tuning of the networked loop (`wncs design pi`): NLopt over (Kp, Ki) for the
# largest stable constant delay (lib/loop), the expected step cost of the jump-linear loop under a random
# delay (lib/loop), the median IAE of Monte Carlo runs of the full loop (lib/sim) or the spectral abscissa of
# the loop's DDE (15)-(16) (lib/tds).
add_library(wncs_tune src/pi.cpp src/abscissa.cpp src/request.cpp)
target_include_directories(wncs_tune PUBLIC include)
target_link_libraries(wncs_tune PUBLIC wncs_loop wncs_sim wncs_design wncs_tds wncs_core PRIVATE NLopt::nlopt fmt::fmt)
