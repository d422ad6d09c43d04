#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>

#include "wncs/core/error.hpp"
#include "wncs/core/number.hpp"
#include "wncs/core/text.hpp"
#include "wncs/sysid/data.hpp"

namespace wncs::sysid {
namespace {

std::string trim(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  std::string out(s.substr(b, e - b));
  if (out.size() >= 2 && out.front() == '"' && out.back() == '"') out = out.substr(1, out.size() - 2);
  return out;
}

std::vector<std::string> split(std::string_view line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    auto end = line.find(',', start);
    out.push_back(trim(line.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start)));
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  return out;
}

/// Strip a trailing comment and the line end; true when something is left.
std::string_view content(std::string_view line) {
  auto hash = line.find('#');
  if (hash != std::string_view::npos) line = line.substr(0, hash);
  while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.remove_suffix(1);
  while (!line.empty() && std::isspace(static_cast<unsigned char>(line.front()))) line.remove_prefix(1);
  return line;
}

}  // namespace

IoData read_csv(std::istream& in, const std::string& source, const CsvColumns& cols) {
  IoData d;
  d.source = source;
  std::string raw;
  int lineno = 0;
  std::vector<std::string> header;
  int header_line = 0;
  std::size_t it = 0, iu = 0, iy = 0, need = 0;
  while (std::getline(in, raw)) {
    ++lineno;
    if (!raw.empty() && raw.back() == '\r') raw.pop_back();
    auto line = content(raw);
    if (line.empty()) continue;
    if (header.empty()) {
      header = split(line);
      header_line = lineno;
      auto find = [&](const std::string& name, const char* role) {
        auto pos = std::find(header.begin(), header.end(), name);
        if (pos == header.end()) {
          std::string have;
          for (const auto& h : header) have += (have.empty() ? "" : ", ") + ("'" + h + "'");
          throw InputError(fmt::format("{}:{}: no {} column '{}' in the header (columns: {}); choose one with --{}-col",
                                       source, lineno, role, name, have, role));
        }
        return static_cast<std::size_t>(pos - header.begin());
      };
      it = find(cols.time, "time");
      iu = find(cols.input, "input");
      iy = find(cols.output, "output");
      need = std::max({it, iu, iy}) + 1;
      continue;
    }
    auto f = split(line);
    if (f.size() < need)
      throw InputError(fmt::format("{}:{}: {} field(s), but column '{}' is field {} of the header (line {})", source,
                                   lineno, f.size(),
                                   need - 1 == it   ? cols.time
                                   : need - 1 == iu ? cols.input
                                                    : cols.output,
                                   need, header_line));
    auto number = [&](std::size_t k, const std::string& name) {
      const std::string& s = f[k];
      double v = 0;
      auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
      // from_chars rejects a leading '+'; accept it as people write it.
      if (ec != std::errc() && !s.empty() && s[0] == '+') {
        auto r = std::from_chars(s.data() + 1, s.data() + s.size(), v);
        ptr = r.ptr;
        ec = r.ec;
      }
      if (s.empty() || ec != std::errc() || ptr != s.data() + s.size())
        throw InputError(fmt::format("{}:{}: column '{}' must be a number, got '{}'", source, lineno, name, echo(s)));
      if (!std::isfinite(v))
        throw InputError(fmt::format("{}:{}: column '{}' must be finite, got '{}'", source, lineno, name, echo(s)));
      return v;
    };
    double t = number(it, cols.time), u = number(iu, cols.input), y = number(iy, cols.output);
    if (!d.t.empty() && !(t > d.t.back()))
      throw InputError(fmt::format("{}:{}: time must be strictly increasing, got {} after {} (line {}){}", source,
                                   lineno, f[it], fmt::format("{}", d.t.back()), d.line.back(),
                                   t == d.t.back() ? ": duplicate time" : ""));
    d.t.push_back(t);
    d.u.push_back(u);
    d.y.push_back(y);
    d.line.push_back(lineno);
  }
  if (header.empty())
    throw InputError(
        fmt::format("{}: no header line (expected columns {}, {}, {})", source, cols.time, cols.input, cols.output));
  if (d.size() < 2)
    throw InputError(fmt::format("{}: too few samples: {} data line(s), at least 2 needed", source, d.size()));
  return d;
}

IoData read_csv_file(const std::string& path, const CsvColumns& cols) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("cannot read data file '{}': {}", path, std::strerror(errno)));
  return read_csv(in, path, cols);
}

IndexRange select(const IoData& d, const Window& w) {
  IndexRange r;
  r.first = static_cast<std::size_t>(std::lower_bound(d.t.begin(), d.t.end(), w.start) - d.t.begin());
  r.last = static_cast<std::size_t>(std::upper_bound(d.t.begin(), d.t.end(), w.stop) - d.t.begin());
  if (r.last < r.first) r.last = r.first;
  return r;
}

std::optional<std::string> check_sampling_interval(const IoData& d, double T) {
  if (d.size() < 2 || !(T > 0)) return std::nullopt;
  std::vector<double> dt;
  dt.reserve(d.size() - 1);
  for (std::size_t i = 1; i < d.size(); ++i) dt.push_back(d.t[i] - d.t[i - 1]);
  std::nth_element(dt.begin(), dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2), dt.end());
  const double median = dt[dt.size() / 2];
  const double ratio = median / T;
  if (!(ratio >= 100)) return std::nullopt;
  return fmt::format(
      "the samples are {:g} s apart (median), {:g} times the sampling period T = {:g} s: a time "
      "column in ms read as seconds? (pass --time-unit ms, or --T for a slowly sampled plant)",
      median, ratio, T);
}

Window make_window(double start, double stop, std::string_view what) {
  if (!std::isfinite(start) || !std::isfinite(stop))
    throw InputError(fmt::format("{} must be finite times [s], got {}:{}", what, start, stop));
  if (!(stop > start)) throw InputError(fmt::format("{}: STOP must be > START, got '{}:{}'", what, start, stop));
  return Window{start, stop};
}

Window parse_window(const std::string& s, std::string_view what) {
  const auto c = s.find(':');
  if (c == std::string::npos || s.find(':', c + 1) != std::string::npos)
    throw InputError(fmt::format("{} must be START:STOP (seconds), got '{}'", what, echo(s)));
  const auto a = parse_duration(s.substr(0, c)), b = parse_duration(s.substr(c + 1));
  if (!a || !b) throw InputError(fmt::format("{} must be START:STOP (seconds), got '{}'", what, echo(s)));
  if (!(*b > *a)) throw InputError(fmt::format("{}: STOP must be > START, got '{}'", what, echo(s)));
  return Window{*a, *b};
}

}  // namespace wncs::sysid
