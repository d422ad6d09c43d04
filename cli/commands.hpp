#pragma once
// The wncs subcommands. One cmd_<name>.cpp per subcommand; each returns an exit code (wncs::ExitCode).
#include "common.hpp"

namespace wncs::cli {

int cmd_analyze_roots(const Args& args);
int cmd_analyze_tcrit(const Args& args);
int cmd_analyze_margins(const Args& args);
int cmd_analyze_loop(const Args& args);
int cmd_approx_compare(const Args& args);
int cmd_approx_fit(const Args& args);
int cmd_discretize_predictor(const Args& args);
int cmd_discretize_plant(const Args& args);
int cmd_sysid_fit(const Args& args);
int cmd_simulate(const Args& args);
int cmd_estimate(const Args& args);
int cmd_codegen(const Args& args);
int cmd_capture(const Args& args);
int cmd_design_pi(const Args& args);

}  // namespace wncs::cli
