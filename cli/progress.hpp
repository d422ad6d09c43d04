#pragma once
// Progress on stderr for jobs that can take more than about a second: one line rewritten in
// place ("\r"), shown only when stderr is a terminal, only once the job has run for `delay` (a job that
// ends sooner prints nothing), at most 4 times a second, and erased by done(). --quiet turns it off.
// Header-only; every command uses this one helper. WNCS_PROGRESS_DELAY_MS (an integer >= 0) overrides
// the delay (the pty tests and demos use 0 to see it on a short job).
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <string>
#include <string_view>

#include "common.hpp"

namespace wncs::cli {

class Progress {
 public:
  using clock = std::chrono::steady_clock;
  /// `quiet`: the command's --quiet. Shown iff !quiet and stderr is a terminal.
  explicit Progress(bool quiet, std::chrono::milliseconds delay = std::chrono::milliseconds(1000))
      : enabled_(!quiet && stderr_is_terminal()), start_(clock::now()), delay_(delay_from_env(delay)) {}
  ~Progress() { done(); }
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  bool enabled() const { return enabled_; }
  double elapsed() const { return std::chrono::duration<double>(clock::now() - start_).count(); }

  /// Show `text` (one line, no newline) if due.
  void update(std::string_view text) {
    if (!enabled_) return;
    const auto now = clock::now();
    if (now - start_ < delay_ || (shown_ && now - last_ < std::chrono::milliseconds(250))) return;
    last_ = now;
    std::string line(text);
    if (line.size() < width_) line.append(width_ - line.size(), ' ');  // cover a longer previous line
    width_ = text.size();
    std::cerr << '\r' << line << std::flush;
    shown_ = true;
  }
  /// Erase the line (if one was shown); called by the destructor too.
  void done() {
    if (!shown_) return;
    std::cerr << '\r' << std::string(width_, ' ') << '\r' << std::flush;
    shown_ = false;
  }

 private:
  static std::chrono::milliseconds delay_from_env(std::chrono::milliseconds fallback) {
    const char* e = std::getenv("WNCS_PROGRESS_DELAY_MS");
    if (!e || !*e) return fallback;
    char* end = nullptr;
    const long v = std::strtol(e, &end, 10);
    return (*end == '\0' && v >= 0 && v <= 3600000) ? std::chrono::milliseconds(v) : fallback;
  }
  bool enabled_;
  clock::time_point start_, last_{};
  std::chrono::milliseconds delay_;
  bool shown_ = false;
  std::size_t width_ = 0;
};

}  // namespace wncs::cli
