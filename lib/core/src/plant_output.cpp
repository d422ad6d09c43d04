// The plant output's name and unit from [plant] output and unit.
#include "wncs/core/plant_output.hpp"

#include <cctype>

namespace wncs {

namespace {

std::string read_name(const Config& cfg, const char* key, std::string fallback) {
  const std::string v = cfg.string(key, std::move(fallback));
  bool ok = !v.empty() && v.size() <= 32 && v.front() != ' ' && v.back() != ' ';
  for (const unsigned char c : v)
    ok = ok && (std::isalnum(c) || c >= 0x80 || c == '_' || c == '-' || c == '/' || c == '%' || c == '.' || c == ' ');
  if (!ok)
    cfg.fail(key,
             "must be a name of 1 to 32 letters, digits, '_', '-', '/', '%', '.' or inner spaces (\"temperature\", "
             "\"degC\")");
  return v;
}

}  // namespace

PlantOutput plant_output_from_config(const Config& cfg) {
  PlantOutput o;
  o.from_file = cfg.has("plant.output") || cfg.has("plant.unit");
  o.name = read_name(cfg, "plant.output", o.name);
  o.unit = read_name(cfg, "plant.unit", o.unit);
  return o;
}

}  // namespace wncs
