#include "common.hpp"

#include "wncs/core/number.hpp"
#include "wncs/core/output.hpp"
#include "wncs/core/text.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>

namespace wncs::cli {

Format parse_format(const std::string& s) {
  if (s == "table") return Format::table;
  if (s == "json") return Format::json;
  if (s == "csv") return Format::csv;
  throw UsageError(fmt::format("--format must be one of table, json, csv; got '{}'", echo(s)));
}

std::optional<Parsed> parse(const Args& args, po::options_description& desc, std::string_view synopsis,
                            std::string_view description, std::string_view examples, bool with_format,
                            const po::positional_options_description* positional, const HelpDefaults& help_defaults) {
  po::options_description common("Common options");
  common.add_options()("help,h", "show this help and exit")(
      "config,c", po::value<std::string>()->value_name("FILE"),
      "system description file (TOML, docs/system-file.md); default: the paper's system (examples/paper.toml)");
  if (with_format)
    common.add_options()("format,f", po::value<std::string>()->default_value("table")->value_name("FMT"),
                         "output format: table (for people), json or csv (for scripts)");
  po::options_description all;
  all.add(desc).add(common);
  Parsed p;
  try {
    po::command_line_parser parser(args.words);
    parser.options(all).style(po::command_line_style::default_style & ~po::command_line_style::allow_guessing);
    if (positional) parser.positional(*positional);
    po::store(parser.run(), p.vm);
    if (p.vm.count("help")) {
      std::cout << "Usage: " << args.command << " " << synopsis << "\n\n" << description << "\n\n" << all;
      std::cout << "\nDurations (a delay, a period, a time) are seconds; every duration option also takes a unit\n"
                   "suffix: 20ms, 0.02s, 20000us.\n";
      if (!examples.empty()) std::cout << "\nExamples:\n" << examples;
      if (help_defaults && p.vm.count("config")) {
        // The defaults the named file gives the flags; a file that cannot be read says why, in place of the list.
        const std::string file = p.vm["config"].as<std::string>();
        std::string text;
        try {
          text = help_defaults(Config::from_file(file));
        } catch (const std::exception& e) {
          text = std::string("  (") + e.what() + ")\n";
        }
        std::cout << "\nEffective defaults with --config " << echo(file)
                  << " (the file's keys over the defaults above):\n"
                  << (text.empty() ? std::string("  (the file sets none of these flags)\n") : text);
      }
      std::cout << std::flush;
      return std::nullopt;
    }
    po::notify(p.vm);
  } catch (const po::error& e) {
    throw UsageError(e.what());
  }
  if (p.vm.count("config")) p.config_path = p.vm["config"].as<std::string>();
  if (with_format) p.format = parse_format(p.vm["format"].as<std::string>());
  return p;
}

// Call it (and any other function that may throw) before a brace-initialised aggregate, never inside one: GCC 12
// destroys the members already built twice when a later initialiser throws (`R q{{}, load_config(p)}` aborted
// with "double free" on a malformed file in the Release build).
Config load_config(const Parsed& p) {
  return p.config_path ? Config::from_file(*p.config_path) : Config::builtin_default();
}

double parse_number(const std::string& s, std::string_view what) {
  auto v = parse_finite(s);
  if (!v) throw UsageError(fmt::format("{} must be a finite number, got '{}'", what, echo(s)));
  return *v;
}

double parse_duration(const std::string& s, std::string_view what) {
  auto v = wncs::parse_duration(s);
  if (!v)
    throw UsageError(fmt::format("{} must be a duration: seconds, or a number with a unit s, ms or us (20ms), got '{}'",
                                 what, echo(s)));
  return *v;
}

namespace {
template <class Parse>
std::vector<double> range_of(const std::string& s, std::string_view what, Parse one) {
  auto a = s.find(':');
  auto b = a == std::string::npos ? a : s.find(':', a + 1);
  if (a == std::string::npos || b == std::string::npos)
    throw UsageError(fmt::format("{} must be START:STOP:STEP, got '{}'", what, echo(s)));
  double start = one(s.substr(0, a), what);
  double stop = one(s.substr(a + 1, b - a - 1), what);
  double step = one(s.substr(b + 1), what);
  if (!(step > 0)) throw UsageError(fmt::format("{}: STEP must be > 0, got '{}'", what, echo(s)));
  if (!(stop >= start)) throw UsageError(fmt::format("{}: STOP must be >= START, got '{}'", what, echo(s)));
  const double n = std::floor((stop - start) / step + 1e-9);
  if (!(n <= 1e6)) throw UsageError(fmt::format("{}: more than a million points, got '{}'", what, echo(s)));
  std::vector<double> grid;
  for (long i = 0; i <= static_cast<long>(n); ++i) grid.push_back(start + static_cast<double>(i) * step);
  return grid;
}
}  // namespace

std::vector<double> parse_range(const std::string& s, std::string_view what) {
  return range_of(s, what, [](const std::string& w, std::string_view wh) { return parse_number(w, wh); });
}

std::vector<double> parse_duration_range(const std::string& s, std::string_view what) {
  return range_of(s, what, [](const std::string& w, std::string_view wh) { return parse_duration(w, wh); });
}

std::vector<double> parse_duration_list(const std::string& s, std::string_view what) {
  std::vector<double> out;
  for (const auto& w : parse_word_list(s)) out.push_back(parse_duration(w, what));
  if (out.empty())
    throw UsageError(fmt::format("{} must be a comma-separated list of durations, got '{}'", what, echo(s)));
  return out;
}

std::vector<std::string> parse_word_list(const std::string& s) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= s.size()) {
    auto end = s.find(',', start);
    if (end == std::string::npos) end = s.size();
    std::string w = s.substr(start, end - start);
    while (!w.empty() && std::isspace(static_cast<unsigned char>(w.front()))) w.erase(w.begin());
    while (!w.empty() && std::isspace(static_cast<unsigned char>(w.back()))) w.pop_back();
    if (!w.empty()) out.push_back(w);
    start = end + 1;
  }
  return out;
}

std::vector<double> parse_number_list(const std::string& s, std::string_view what) {
  std::vector<double> out;
  for (const auto& w : parse_word_list(s)) out.push_back(parse_number(w, what));
  if (out.empty())
    throw UsageError(fmt::format("{} must be a comma-separated list of numbers, got '{}'", what, echo(s)));
  return out;
}

void write_file_atomic(const std::string& path, const std::string& content) {
  OutputSet set;
  set.add(path, content);
  set.commit(&std::cout);
}

void implausible(const std::optional<std::string>& problem, bool allow) {
  if (!problem) return;
  if (!allow) throw InputError(*problem + "; --allow-implausible proceeds anyway");
  std::cerr << "warning: " << *problem << "\n";
}

bool stderr_is_terminal() { return ::isatty(2) == 1; }

}  // namespace wncs::cli
