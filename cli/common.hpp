#pragma once
// Shared plumbing of the wncs subcommands: option parsing with Boost.Program_options, --help text,
// the system file, output formats. Each cmd_<name>.cpp parses its own options and calls one lib function.
#include <boost/program_options.hpp>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "wncs/core/config.hpp"
#include "wncs/core/error.hpp"
#include "wncs/core/system.hpp"
#include "wncs/design/plausible.hpp"

namespace wncs::cli {

namespace po = boost::program_options;

/// Arguments after the subcommand words (argv[0] is the full command name, e.g. "wncs analyze roots").
struct Args {
  std::string command;             ///< "wncs analyze roots"
  std::vector<std::string> words;  ///< the options and operands
};

enum class Format { table, json, csv };

/// The usual parse: `desc` holds the command's own options; --help, --config and (when with_format)
/// --format are added here. Prints help and returns nullopt when --help was given. Unknown options,
/// missing values and bad operands throw UsageError.
struct Parsed {
  po::variables_map vm;
  std::optional<std::string> config_path;
  Format format = Format::table;
};
/// `help_defaults` (may be empty): with --help and --config FILE, the defaults FILE gives the flags, one line each
/// ("  --tm-max 8 ([sim] tm_max in heater.toml:22)"), printed after the options under "Effective defaults".
using HelpDefaults = std::function<std::string(const Config&)>;
std::optional<Parsed> parse(const Args& args, po::options_description& desc, std::string_view synopsis,
                            std::string_view description, std::string_view examples, bool with_format = true,
                            const po::positional_options_description* positional = nullptr,
                            const HelpDefaults& help_defaults = {});

/// The system file named by --config, or the built-in paper system.
Config load_config(const Parsed& p);

/// Parse "table|json|csv".
Format parse_format(const std::string& s);

/// Parse "START:STOP:STEP" into a grid (inclusive of STOP within rounding); throws UsageError naming `what`.
std::vector<double> parse_range(const std::string& s, std::string_view what);
/// The same with durations: seconds or a unit suffix on each of START, STOP, STEP ("0:1s:10ms").
std::vector<double> parse_duration_range(const std::string& s, std::string_view what);
/// A comma-separated list of durations ("0.04,240ms,1s").
std::vector<double> parse_duration_list(const std::string& s, std::string_view what);
/// Parse a comma-separated list of numbers ("0.04,0.24,1").
std::vector<double> parse_number_list(const std::string& s, std::string_view what);
/// Parse a comma-separated list of words.
std::vector<std::string> parse_word_list(const std::string& s);
/// A finite number from an option value; throws UsageError naming the option.
double parse_number(const std::string& s, std::string_view what);
/// A duration in seconds from an option value ("0.02", "20ms", "500us"); throws UsageError naming the option.
double parse_duration(const std::string& s, std::string_view what);

/// Write `content` to `path` atomically (lib/core output.hpp: regular files only, mkstemp temporary
/// file + rename, so a failure never leaves half a file); "-" writes to standard output.
void write_file_atomic(const std::string& path, const std::string& content);

/// Look up an option's choice (`f` throws InputError for an unknown name): an unknown choice on the
/// command line is a usage error (exit 2), like any other bad option.
template <class F>
auto usage_choice(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const InputError& e) {
    throw UsageError(e.what());
  }
}

/// The plausibility checks (a unit mistake caught before it gives a quiet wrong answer): an
/// error (InputError naming --allow-implausible) unless `allow`, then a one-line warning on stderr.
void implausible(const std::optional<std::string>& problem, bool allow);
/// The checks themselves are lib/design's (plausible.hpp), the Python module's too.
using design::implausible_sampling;
using design::slowest_time_constant;

/// True when stderr is a terminal (progress is shown only then).
bool stderr_is_terminal();

}  // namespace wncs::cli
