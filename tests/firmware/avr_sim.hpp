#pragma once
// The firmware tests use lib/firmware's libsimavr wrapper (the one `wncs codegen --report` runs), under
// the short name fwtest::AvrSim.
#include "../../lib/firmware/src/avr_sim.hpp"

namespace fwtest {
using wncs::codegen::detail::AvrSim;
using wncs::codegen::detail::Marker;
using wncs::codegen::detail::kGPIOR0;
using wncs::codegen::detail::kOCR2A;
}  // namespace fwtest
