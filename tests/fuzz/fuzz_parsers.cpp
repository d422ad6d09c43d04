// Seeded mutation fuzzer for every parser of user files and specs, so that they stay robust:
// the TOML system file (through every module's reader), sysid CSV logs, estimator event logs, delay
// traces and --delay specs. Each target starts from a corpus of real inputs (examples/ and a few
// hand-written specs), applies random byte-level and token-level mutations, and feeds the result to
// the parser. A parser may throw wncs::InputError (or UsageError); anything else, a crash, a hang or
// a sanitizer report is a failure. Deterministic for a given --seed; bounded by --seconds.
//
//   wncs_fuzz --target toml|csv|events|trace|delay|all --seconds N [--seed S] [--corpus DIR]
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "wncs/approx/series.hpp"
#include "wncs/core/config.hpp"
#include "wncs/core/error.hpp"
#include "wncs/core/number.hpp"
#include "wncs/core/system.hpp"
#include "wncs/sim/estimate.hpp"
#include "wncs/sim/loop.hpp"
#include "wncs/sim/network.hpp"
#include "wncs/sysid/data.hpp"

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Tokens that reach interesting branches of the parsers.
const std::vector<std::string> kTokens{"=",
                                       "[",
                                       "]",
                                       "[[",
                                       "]]",
                                       "\"",
                                       "'",
                                       ",",
                                       ":",
                                       "#",
                                       "\n",
                                       "\r\n",
                                       "\t",
                                       " ",
                                       ".",
                                       "-",
                                       "+",
                                       "e",
                                       "E",
                                       "1e308",
                                       "-1e308",
                                       "1e-320",
                                       "nan",
                                       "inf",
                                       "-inf",
                                       "0x1p3",
                                       "0",
                                       "-0",
                                       "1e39",
                                       "1e-50",
                                       "99999999999999999999",
                                       "ms",
                                       "us",
                                       "s",
                                       "20ms",
                                       "true",
                                       "false",
                                       "[plant]",
                                       "[sampling]",
                                       "[controller]",
                                       "[sim]",
                                       "[dde]",
                                       "[approx.series.x]",
                                       "[network]",
                                       "[codegen]",
                                       "[sysid]",
                                       "num",
                                       "den",
                                       "T",
                                       "kp",
                                       "dead_time",
                                       "delay",
                                       "uniform:",
                                       "constant:",
                                       "bursty:",
                                       "trace:",
                                       "t,u,y",
                                       "t,event,seq",
                                       "send",
                                       "recv",
                                       "\xff",
                                       "\xc3\xa9",
                                       std::string(1, '\0'),
                                       "`",
                                       "$(",
                                       "system(\"x\")",
                                       "\\",
                                       "\\u0000",
                                       "\"\"\"",
                                       "'''"};

std::string mutate(std::string s, std::mt19937_64& rng) {
  auto pick = [&](std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(rng() % n); };
  const int rounds = 1 + static_cast<int>(rng() % 8);
  for (int r = 0; r < rounds; ++r) {
    const std::size_t at = pick(s.size() + 1);
    switch (rng() % 8) {
      case 0:  // flip a byte
        if (!s.empty()) s[pick(s.size())] = static_cast<char>(rng() & 0xff);
        break;
      case 1:  // delete a span
        if (!s.empty()) s.erase(pick(s.size()), 1 + pick(16));
        break;
      case 2:  // insert a token
        s.insert(at, kTokens[pick(kTokens.size())]);
        break;
      case 3:  // duplicate a span
        if (!s.empty()) {
          const std::size_t a = pick(s.size());
          s.insert(at, s.substr(a, 1 + pick(64)));
        }
        break;
      case 4:  // replace a number-looking run by an extreme token
        for (std::size_t i = at; i < s.size(); ++i)
          if (std::isdigit(static_cast<unsigned char>(s[i]))) {
            std::size_t j = i;
            while (j < s.size() &&
                   (std::isdigit(static_cast<unsigned char>(s[j])) || s[j] == '.' || s[j] == 'e' || s[j] == '-'))
              ++j;
            s.replace(i, j - i, kTokens[18 + pick(12)]);
            break;
          }
        break;
      case 5:  // truncate
        s.resize(pick(s.size() + 1));
        break;
      case 6:  // swap two lines
      {
        std::vector<std::string> lines;
        std::istringstream in(s);
        for (std::string l; std::getline(in, l);) lines.push_back(l);
        if (lines.size() > 1) std::swap(lines[pick(lines.size())], lines[pick(lines.size())]);
        s.clear();
        for (auto& l : lines) s += l + "\n";
        break;
      }
      default:  // insert random bytes
        for (std::size_t k = 0, n = 1 + pick(8); k < n; ++k) s.insert(at, 1, static_cast<char>(rng() & 0xff));
    }
    if (s.size() > 1 << 16) s.resize(1 << 16);
  }
  return s;
}

std::string g_tmpdir;

std::string to_temp(const std::string& name, const std::string& content) {
  const std::string p = g_tmpdir + "/" + name;
  std::ofstream(p, std::ios::binary) << content;
  return p;
}

// The parsers under test: each may throw InputError/UsageError on bad input, nothing else.
void toml_target(const std::string& text) {
  const wncs::Config cfg = wncs::Config::from_string(text, "fuzz.toml");
  wncs::System sys = wncs::system_from_config(cfg);
  wncs::sim::SimOptions o = wncs::sim::sim_options_from_config(cfg);
  (void)sys;
  for (const auto& name : wncs::approx::series_names(&cfg)) {
    if (name.rfind("ise", 0) == 0) continue;  // fitted series run an optimisation: not a parser
    (void)wncs::approx::series_by_name(name, &cfg);
  }
  (void)o;
}

void csv_target(const std::string& text) {
  std::istringstream in(text);
  (void)wncs::sysid::read_csv(in, "fuzz.csv");
}

void events_target(const std::string& text) {
  auto ev = wncs::sim::parse_event_log(text, "fuzz-events.csv");
  if (ev.events.size() < 2000) (void)wncs::sim::replay_estimator(ev.events, 0.02, 0.0);
}

void trace_target(const std::string& text) {
  const std::string p = to_temp("trace.csv", text);
  (void)wncs::sim::parse_delay_spec("trace:" + p);
}

void delay_target(const std::string& text) {
  (void)wncs::sim::parse_delay_spec(text);
  (void)wncs::parse_duration(text);
  (void)wncs::parse_finite(text);
}

struct Target {
  const char* name;
  std::function<void(const std::string&)> run;
  std::vector<std::string> seeds;
};

}  // namespace

int main(int argc, char** argv) {
  std::string which = "all", corpus = WNCS_SOURCE_DIR "/examples";
  double seconds = 10;
  unsigned long long seed = 1;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--target")
      which = v;
    else if (k == "--seconds")
      seconds = std::atof(v.c_str());
    else if (k == "--seed")
      seed = std::strtoull(v.c_str(), nullptr, 10);
    else if (k == "--corpus")
      corpus = v;
    else {
      std::cerr << "usage: wncs_fuzz --target toml|csv|events|trace|delay|all --seconds N [--seed S] [--corpus DIR]\n";
      return 2;
    }
  }
  char tmpl[] = "/tmp/wncs-fuzz-XXXXXX";
  if (!::mkdtemp(tmpl)) return 1;
  g_tmpdir = tmpl;

  std::vector<std::string> toml, csv, events, trace;
  for (const auto& e : fs::directory_iterator(corpus)) {
    const std::string name = e.path().filename().string();
    const std::string text = slurp(e.path());
    if (e.path().extension() == ".toml")
      toml.push_back(text);
    else if (name.find("trace") != std::string::npos && name != "table1-trace.csv")
      trace.push_back(text);
    else if (name == "table1-trace.csv")
      events.push_back(text);
    else if (e.path().extension() == ".csv")
      csv.push_back(text);
  }
  toml.push_back(
      "[approx.series.mine]\nnum = [1.0, -0.5]\nden = [1.0, 0.5]\n[sim]\nseries = \"mine\"\ndelay = "
      "\"uniform:30ms:130ms\"\n");
  // Shapes that overflowed toml++'s recursion (a header of 100,000 dotted parts) or aborted the Release build
  // (malformed TOML), and near-limit ones the shape check must let through: mutations grow and cut them.
  {
    std::string header = "[a", nested = "x = ", inline_tables = "y = ";
    for (int i = 0; i < 2000; ++i) header += ".a";
    for (int i = 0; i < 40; ++i) nested += "[", inline_tables += "{b = ";
    toml.push_back("[plant]\nnum = [1.0]\n" + header + "]\n");
    toml.push_back(nested + "1.5\n");
    toml.push_back(inline_tables + "1\n");
    toml.push_back("[a.b.c.d.e.f.g.h.i.j.k.l.m.n.o]\nx = [[1.5, 2.5], [{p.q.r = 1979-05-27T07:32:00.999}]]\n");
    toml.push_back("[plant\nnum = [1.0]\n");
    toml.push_back("s = \"\"\"a.b.c\n[[[\"\"\"\nt = 'x.y'\n");
  }
  csv.push_back("# comment\nt,u,y\n0,1,0\n0.02,1,0.1\n0.04,1,0.2\n");
  events.push_back("t,event,seq\n0,send,0\n35,recv,0\n20,send,1\n");
  trace.push_back("forward,backward\n0.01,0.02\n0.015,0.03\n");
  std::vector<std::string> delays{"uniform:0.03:0.13",
                                  "constant:0.2",
                                  "bursty:0.03:0.13:0.6",
                                  "uniform:30ms:130ms",
                                  "constant:500us",
                                  "0.02s",
                                  "20ms"};
  std::vector<Target> targets{{"toml", toml_target, toml},
                              {"csv", csv_target, csv},
                              {"events", events_target, events},
                              {"trace", trace_target, trace},
                              {"delay", delay_target, delays}};
  std::size_t active = 0;
  for (const auto& t : targets) active += which == "all" || which == t.name;
  if (active == 0) {
    std::cerr << "wncs_fuzz: unknown --target " << which << "\n";
    return 2;
  }
  int status = 0;
  for (auto& t : targets) {
    if (which != "all" && which != t.name) continue;
    if (t.seeds.empty()) {
      std::cerr << "wncs_fuzz: no corpus for " << t.name << " in " << corpus << "\n";
      status = 1;
      continue;
    }
    std::mt19937_64 rng(seed);
    const auto stop =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds / static_cast<double>(active));
    long runs = 0, rejected = 0;
    std::string input;
    while (std::chrono::steady_clock::now() < stop) {
      input = runs < static_cast<long>(t.seeds.size()) ? t.seeds[static_cast<std::size_t>(runs)]
                                                       : mutate(t.seeds[rng() % t.seeds.size()], rng);
      ++runs;
      try {
        t.run(input);
      } catch (const wncs::InputError&) {
        ++rejected;
      } catch (const wncs::UsageError&) {
        ++rejected;
      } catch (const std::exception& e) {
        // Anything else escaping a parser is a bug: keep the input for the report.
        const std::string keep = g_tmpdir + "/crash-" + t.name;
        std::ofstream(keep, std::ios::binary) << input;
        std::cerr << "wncs_fuzz: " << t.name << ": unexpected " << typeid(e).name() << ": " << e.what()
                  << " (input kept in " << keep << ")\n";
        return 1;
      }
    }
    std::cerr << "wncs_fuzz: " << t.name << ": " << runs << " inputs, " << rejected << " rejected with a message, seed "
              << seed << "\n";
  }
  std::error_code ec;
  fs::remove_all(g_tmpdir, ec);
  return status;
}
