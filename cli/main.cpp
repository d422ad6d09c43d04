// wncs: design control loops that run over a wireless network with random delay.
// main dispatches to one function per subcommand (cli/commands.hpp); errors are reported here,
// as one line on stderr, with the named exit codes of wncs::ExitCode.
#include <fmt/format.h>

#include <array>
#include <exception>
#include <iostream>
#include <string_view>

#include "commands.hpp"

#include "wncs/core/text.hpp"
#include "wncs/version.hpp"

namespace {

using namespace wncs;
using namespace wncs::cli;

struct Command {
  std::string_view group;  ///< first word ("analyze"); a command with no subcommands has an empty name
  std::string_view name;   ///< second word ("roots"), or empty
  std::string_view summary;
  int (*run)(const Args&);
};

// The command table (the commands are data, not code paths). The order is the workflow's order.
constexpr std::array kCommands{
    Command{"sysid", "fit", "identify a first-order (+ dead time) plant from logged data (NLopt)", cmd_sysid_fit},
    Command{"analyze", "roots", "rightmost characteristic roots of the delayed loop, one delay or a sweep",
            cmd_analyze_roots},
    Command{"analyze", "tcrit", "critical delay (delay margin) and every stability crossing", cmd_analyze_tcrit},
    Command{"analyze", "margins", "gain, phase and delay margins, continuous and sampled (allmargin, Bode plot)",
            cmd_analyze_margins},
    Command{"analyze", "loop", "the sampled loop with its predictor: poles per constant delay, t_m map",
            cmd_analyze_loop},
    Command{"design", "pi", "tune Kp, Ki for the delay the loop will meet: delay margin, expected cost, IAE (NLopt)",
            cmd_design_pi},
    Command{"approx", "compare", "rational delay approximations and their exact ISE (Table 3)", cmd_approx_compare},
    Command{"approx", "fit", "fit an approximant that minimises the exact ISE (NLopt)", cmd_approx_fit},
    Command{"discretize", "plant", "discretize the plant: zoh, foh, tustin, euler, impulse, matched, gbt ...",
            cmd_discretize_plant},
    Command{"discretize", "predictor", "exact symbolic Smith-predictor coefficients in the delay (eqs. 10-12)",
            cmd_discretize_predictor},
    Command{"simulate", "", "simulate the networked loop of Fig. 6 (estimator, predictor, PI, random delay)",
            cmd_simulate},
    Command{"estimate", "", "replay a logged event trace through the delay estimator (section 3)", cmd_estimate},
    Command{"codegen", "", "emit Arduino firmware for the UNO (AVR) or the DUE (SAM)", cmd_codegen},
    Command{"capture", "", "record protocol frames from a serial port into logs for sysid fit and estimate",
            cmd_capture},
};

void print_usage(std::ostream& os) {
  os << "Usage: wncs COMMAND [SUBCOMMAND] [OPTIONS]\n\n"
        "Design control loops that run over a wireless network with random delay: from a motor's\n"
        "logged data to firmware. With no --config FILE, every command uses the paper's system\n"
        "(plant 4.159/(s+3.888), T = 0.02 s, Kp = 1.69, Ki = 0.1488).\n\nCommands (in workflow order):\n";
  for (const auto& c : kCommands) {
    std::string word = c.name.empty() ? std::string(c.group) : fmt::format("{} {}", c.group, c.name);
    os << fmt::format("  {:<22} {}\n", word, c.summary);
  }
  os << "\nOptions:\n  -h, --help     show this help (also after any command: wncs analyze roots --help)\n"
        "  --version      print the version\n\n"
        "Exit codes: 0 ok, 1 input or computation error, 2 usage error, 3 a requirement not met.\n"
        "Start with:  wncs analyze tcrit     (the paper's critical delay)\n";
}

int dispatch(int argc, char** argv) {
  std::vector<std::string> words(argv + 1, argv + argc);
  if (words.empty()) {
    print_usage(std::cerr);
    return static_cast<int>(ExitCode::usage);
  }
  if (words[0] == "--help" || words[0] == "-h" || words[0] == "help") {
    print_usage(std::cout);
    return 0;
  }
  if (words[0] == "--version") {
    std::cout << "wncs " << WNCS_VERSION << "\n";
    return 0;
  }
  bool group_known = false;
  for (const auto& c : kCommands) {
    if (c.group != words[0]) continue;
    group_known = true;
    if (c.name.empty()) return c.run(Args{fmt::format("wncs {}", c.group), {words.begin() + 1, words.end()}});
    if (words.size() >= 2 && c.name == words[1])
      return c.run(Args{fmt::format("wncs {} {}", c.group, c.name), {words.begin() + 2, words.end()}});
  }
  if (!group_known) throw UsageError(fmt::format("unknown command '{}' (see 'wncs --help')", wncs::echo(words[0])));
  std::string subs;
  for (const auto& c : kCommands)
    if (c.group == words[0]) subs += (subs.empty() ? "" : ", ") + std::string(c.name);
  const bool asked_help = words.size() >= 2 && (words[1] == "--help" || words[1] == "-h");
  if (asked_help) {
    std::cout << fmt::format("Usage: wncs {} SUBCOMMAND [OPTIONS]\n\nSubcommands:\n", words[0]);
    for (const auto& c : kCommands)
      if (c.group == words[0]) std::cout << fmt::format("  {:<12} {}\n", c.name, c.summary);
    std::cout << fmt::format("\nSee 'wncs {} SUBCOMMAND --help'.\n", words[0]);
    return 0;
  }
  if (words.size() < 2) throw UsageError(fmt::format("'wncs {}' needs a subcommand: {}", words[0], subs));
  throw UsageError(fmt::format("unknown subcommand '{} {}'; expected one of: {}", words[0], words[1], subs));
}

}  // namespace

/// Every message is one line: control characters in it (from echoed input) are escaped
/// at this one place too, and a runaway message is cut.
constexpr std::size_t kMessageMax = 1000;

int main(int argc, char** argv) {
  try {
    return dispatch(argc, argv);
  } catch (const UsageError& e) {
    std::cerr << "wncs: usage error: " << wncs::echo(e.what(), kMessageMax) << "\n";
    return static_cast<int>(ExitCode::usage);
  } catch (const InputError& e) {
    std::cerr << "wncs: error: " << wncs::echo(e.what(), kMessageMax) << "\n";
    return static_cast<int>(ExitCode::error);
  } catch (const std::bad_alloc&) {
    std::cerr << "wncs: error: out of memory: the problem is too large for this machine (a smaller order, grid or "
                 "duration)\n";
    return static_cast<int>(ExitCode::error);
  } catch (const std::exception& e) {
    std::cerr << "wncs: error: " << wncs::echo(e.what(), kMessageMax) << "\n";
    return static_cast<int>(ExitCode::error);
  }
}
