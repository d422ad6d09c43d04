// Placeholder: replaced by the module that implements this command.
#include "commands.hpp"

namespace wncs::cli {
int cmd_approx_compare(const Args& args) { throw InputError(args.command + " is not implemented yet"); }
}  // namespace wncs::cli
