#include "wncs/codegen/fail_safe.hpp"

#include "wncs/codegen/codegen.hpp"

namespace wncs::codegen {

void apply_fail_safe(const Config& cfg, const System& sys, sim::SimOptions& o) {
  const FirmwareOptions fo = options_from_config(cfg);
  o.link_timeout = fo.link_timeout;
  o.safe_drive = safe_drive(sys, fo);  // the drive closest to 0 unless given
}

}  // namespace wncs::codegen
