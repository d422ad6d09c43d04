#pragma once
// The firmware tests use lib/firmware's libsimavr wrapper (the one `wncs codegen --report` runs), under
// the short name fwtest::AvrSim.
#include "../../lib/firmware/src/avr_sim.hpp"

namespace fwtest {
using wncs::firmware::detail::AvrSim;
using wncs::firmware::detail::kGPIOR0;
using wncs::firmware::detail::kOCR2A;
using wncs::firmware::detail::Marker;
}  // namespace fwtest
