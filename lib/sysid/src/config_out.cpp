// --write-config: the identified plant written into a complete system file, every other line kept.
#include <fmt/format.h>

#include <cctype>
#include <cmath>
#include <sstream>

#include "wncs/core/config.hpp"
#include "wncs/core/error.hpp"
#include "wncs/core/system.hpp"
#include "wncs/sysid/fit.hpp"

namespace wncs::sysid {
namespace {

/// Shortest form that reads back to the same double, always a TOML float ("4.0", not "4").
std::string toml_float(double v) {
  std::string s = fmt::format("{}", v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

/// The table name of a header line ("[plant]" -> "plant", "[[a.b]]" -> "a.b"); empty if not a header.
std::string header_name(std::string_view line) {
  std::size_t b = 0;
  while (b < line.size() && (line[b] == ' ' || line[b] == '\t')) ++b;
  if (b >= line.size() || line[b] != '[') return {};
  ++b;
  if (b < line.size() && line[b] == '[') ++b;
  while (b < line.size() && (line[b] == ' ' || line[b] == '\t')) ++b;
  // A header names a table: it starts with a letter, '_' or a quote (a matrix row "[1, 2]," does not).
  if (b >= line.size() ||
      !(std::isalpha(static_cast<unsigned char>(line[b])) || line[b] == '_' || line[b] == '"' || line[b] == '\''))
    return {};
  auto e = line.find(']', b);
  if (e == std::string_view::npos) return {};
  std::string name(line.substr(b, e - b));
  while (!name.empty() && (name.back() == ' ' || name.back() == '\t')) name.pop_back();
  return name;
}

}  // namespace

std::string replace_plant_section(std::string_view text, const FirstOrder& p, std::string_view comment) {
  if (!(p.a > 0) || !std::isfinite(p.K) || !(p.theta >= 0))
    throw InputError(fmt::format("cannot write a plant with K = {}, a = {}, theta = {}", p.K, p.a, p.theta));
  std::string plant;
  for (std::istringstream c{std::string(comment)}; !c.eof();) {
    std::string l;
    std::getline(c, l);
    if (!l.empty()) plant += "# " + l + "\n";
  }
  plant += fmt::format("num = [{}]\nden = [1.0, {}]\ndead_time = {}\n", toml_float(p.K), toml_float(p.a),
                       toml_float(p.theta));
  std::string out;
  bool skipping = false, written = false;
  std::istringstream in{std::string(text)};
  std::string line;
  while (std::getline(in, line)) {
    const std::string name = header_name(line);
    if (!name.empty()) {
      const bool was_skipping = skipping;
      skipping = name == "plant" || name.rfind("plant.", 0) == 0;
      if (was_skipping && !skipping && out.size() >= 2 && out.compare(out.size() - 2, 2, "\n\n") != 0) out += "\n";
      if (name == "plant" && !written) {
        out += line + "\n" + plant;
        written = true;
      }
      if (skipping) continue;
    }
    if (!skipping) out += line + "\n";
  }
  if (!written) out = "[plant]\n" + plant + "\n" + out;

  // Evidence that the file says what we meant: read it back as every command does.
  const Config before = Config::from_string(text, "the input system file");
  const Config after = Config::from_string(out, "the written system file");
  const System s = system_from_config(after);
  if (!(s.plant.tf.num == Poly{p.K}) || !(s.plant.tf.den == Poly{p.a, 1.0}) || s.plant.dead_time != p.theta)
    throw InputError(
        "the written system file does not read back to the identified plant (a [plant] table the "
        "rewriter could not replace, e.g. dotted plant.* keys outside it)");
  for (const char* t :
       {"sampling", "controller", "dde", "network", "approx", "predictor", "sim", "sysid", "codegen", "estimator"})
    if (before.keys(t) != after.keys(t))
      throw InputError(
          fmt::format("the written system file lost keys of [{}]; the input file's layout is not "
                      "supported by the [plant] rewriter",
                      t));
  return out;
}

}  // namespace wncs::sysid
