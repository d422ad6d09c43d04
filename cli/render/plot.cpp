#include "render/plot.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common.hpp"
#include "wncs/core/error.hpp"
#include "wncs/core/output.hpp"
#include "wncs/core/text.hpp"

namespace wncs::cli::render {

namespace fs = std::filesystem;

std::string gnuplot_string(const std::string& s) {
  // Inside single quotes gnuplot does no backslash escapes, no `command` and no @macro substitution;
  // the only special character is the quote itself (written twice). A newline would end the command,
  // so control characters become spaces.
  std::string q = "'";
  for (char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\'')
      q += "''";
    else if (u < 0x20 || u == 0x7f)
      q += ' ';
    else
      q += c;
  }
  return q + "'";
}

namespace {

std::string extension(const std::string& path) { return fs::path(path).extension().string(); }

/// A number gnuplot reads as a number (never "inf"/"nan" text that it would parse as a variable).
std::string gnuplot_num(double v) {
  if (!std::isfinite(v)) throw InputError("--plot: a value to plot is not finite");
  return fmt::format("{:.10g}", v);
}

/// Removes the private folder on every path out.
struct TempDir {
  fs::path path;
  ~TempDir() {
    std::error_code ec;
    if (!path.empty()) fs::remove_all(path, ec);
  }
};

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// gnuplot's reason in one line: the lines it printed (its error names the script line and says why).
std::string gnuplot_reason(const std::string& log) {
  std::string out;
  std::istringstream in(log);
  std::string line;
  while (std::getline(in, line)) {
    std::size_t a = line.find_first_not_of(" \t^");
    if (a == std::string::npos) continue;
    line = line.substr(a);
    out += (out.empty() ? "" : " | ") + line;
  }
  if (out.empty()) return "no message";
  return echo(out, 300);
}

/// Run gnuplot on `script` without a shell; stdout and stderr go to `log`. Returns the exit status
/// (127 when gnuplot is not installed).
int run_gnuplot(const fs::path& script, const fs::path& log) {
  const std::string script_s = script.string(), log_s = log.string();
  const pid_t pid = ::fork();
  if (pid < 0) throw InputError(fmt::format("--plot: cannot start gnuplot: {}", std::strerror(errno)));
  if (pid == 0) {
    const int in = ::open("/dev/null", O_RDONLY);
    const int out = ::open(log_s.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    if (in >= 0) ::dup2(in, 0);
    if (out >= 0) {
      ::dup2(out, 1);
      ::dup2(out, 2);
    }
    char* const argv[] = {const_cast<char*>("gnuplot"), const_cast<char*>(script_s.c_str()), nullptr};
    ::execvp("gnuplot", argv);
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw InputError(fmt::format("--plot: waiting for gnuplot: {}", std::strerror(errno)));
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

}  // namespace

void check_plot_path(const std::string& path) {
  const std::string ext = extension(path);
  if (ext != ".svg" && ext != ".png" && ext != ".pdf")
    throw InputError(fmt::format("--plot: '{}' must end in .svg, .png or .pdf", echo(path)));
  check_output_target(path, "--plot");
}

std::string render(const std::vector<Panel>& panels, const std::string& path, int width, int height_per_panel,
                   const Heatmap* heat) {
  const std::string ext = extension(path);
  std::string term;
  const int height = height_per_panel * static_cast<int>(panels.size());
  // noenhanced: user text is shown as typed (enhanced mode would read ^ _ @ & { } as markup).
  if (ext == ".svg")
    term = fmt::format("svg size {},{} dynamic noenhanced font 'Helvetica,12' background '#ffffff'", width, height);
  else if (ext == ".png")
    term = fmt::format("pngcairo size {},{} noenhanced font 'Helvetica,10'", width, height);
  else if (ext == ".pdf")
    term = fmt::format("pdfcairo size {:.2f}in,{:.2f}in noenhanced font 'Helvetica,8'", width / 100.0, height / 100.0);
  else
    throw InputError(fmt::format("--plot: '{}' must end in .svg, .png or .pdf", echo(path)));

  const char* tmpdir_env = std::getenv("TMPDIR");
  std::string tmpl = std::string(tmpdir_env && *tmpdir_env ? tmpdir_env : "/tmp") + "/wncs-plot-XXXXXX";
  std::vector<char> buf(tmpl.begin(), tmpl.end());
  buf.push_back('\0');
  if (!::mkdtemp(buf.data()))
    throw InputError(fmt::format("--plot: cannot create a temporary folder: {}", std::strerror(errno)));
  TempDir dir{fs::path(buf.data())};
  // gnuplot writes into our private folder under a name we chose; the user's path never reaches it.
  const fs::path image = dir.path / ("plot" + ext);

  std::string script = fmt::format("set terminal {}\nset output {}\nset grid\nset key outside right top\n", term,
                                   gnuplot_string(image.string()));
  if (panels.size() > 1) {
    script += fmt::format("set multiplot layout {},1\n", panels.size());
    // Aligned panels: the same left margin (room for the y tics and label) and the same right margin (room for
    // the widest key entry of any panel, the key sitting outside on the right), so every x axis spans the same
    // columns of the page.
    std::size_t widest = 0;
    for (const auto& p : panels)
      for (const auto& s : p.series) widest = std::max(widest, s.title.size());
    script += fmt::format("set lmargin 10\nset rmargin {}\n", widest + 10);
  }
  int file_no = 0;
  for (const auto& p : panels) {
    script += "unset arrow\nunset label\nunset logscale\nset autoscale\n";
    script += fmt::format("set title {}\nset xlabel {}\nset ylabel {}\n", gnuplot_string(p.title),
                          gnuplot_string(p.xlabel), gnuplot_string(p.ylabel));
    if (p.logx) script += "set logscale x\n";
    if (p.xmin || p.xmax)
      script +=
          fmt::format("set xrange [{}:{}]\n", p.xmin ? gnuplot_num(*p.xmin) : "*", p.xmax ? gnuplot_num(*p.xmax) : "*");
    if (p.ymin || p.ymax)
      script +=
          fmt::format("set yrange [{}:{}]\n", p.ymin ? gnuplot_num(*p.ymin) : "*", p.ymax ? gnuplot_num(*p.ymax) : "*");
    for (const auto& m : p.vlines) {
      script += fmt::format("set arrow from {0},graph 0 to {0},graph 1 nohead dt 2 lw 1.5 lc rgb '#cc0000'\n",
                            gnuplot_num(m.at));
      script += fmt::format("set label {} at {},graph 0.95 left offset 0.5,0 textcolor rgb '#cc0000'\n",
                            gnuplot_string(m.label), gnuplot_num(m.at));
    }
    for (const auto& m : p.hlines) {
      script += fmt::format("set arrow from graph 0,first {0} to graph 1,first {0} nohead dt 3 lw 1 lc rgb '#444444'\n",
                            gnuplot_num(m.at));
      if (!m.label.empty())
        script += fmt::format("set label {} at graph 0.01,first {} left offset 0,0.6 textcolor rgb '#444444'\n",
                              gnuplot_string(m.label), gnuplot_num(m.at));
    }
    std::string plots;
    if (heat && &p == &panels.front()) {
      const auto& h = *heat;
      if (h.palette.find_first_of("`\"\n;@") != std::string::npos) throw InputError("--plot: bad palette");
      const fs::path data = dir.path / fmt::format("d{}.dat", file_no++);
      std::ofstream out(data);
      for (std::size_t i = 0; i < h.x.size() && i < h.z.size(); ++i) {
        for (std::size_t j = 0; j < h.y.size() && j < h.z[i].size(); ++j)
          out << gnuplot_num(h.x[i]) << ' ' << gnuplot_num(h.y[j]) << ' ' << gnuplot_num(h.z[i][j]) << '\n';
        out << "\n";
      }
      script += fmt::format("set cblabel {}\nset cbrange [{}:{}]\nset palette {}\n", gnuplot_string(h.cblabel),
                            h.cbmin ? gnuplot_num(*h.cbmin) : "*", h.cbmax ? gnuplot_num(*h.cbmax) : "*", h.palette);
      plots += fmt::format("{} using 1:2:3 with image notitle", gnuplot_string(data.string()));
    }
    for (const auto& s : p.series) {
      // The style is ours (a fixed word), never user text.
      if (s.style != "lines" && s.style != "points" && s.style != "steps" && s.style != "linespoints")
        throw InputError(fmt::format("--plot: unknown series style '{}'", echo(s.style)));
      const fs::path data = dir.path / fmt::format("d{}.dat", file_no++);
      std::ofstream out(data);
      for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i)
        out << fmt::format("{:.10g} {:.10g}\n", s.x[i], s.y[i]);
      if (s.x.empty()) out << "nan nan\n";
      out.close();
      if (!out)
        throw InputError(fmt::format("--plot: cannot write a temporary data file in {}", echo(dir.path.string())));
      plots += fmt::format("{}{} using 1:2 with {} lw {} title {}", plots.empty() ? "" : ", ",
                           gnuplot_string(data.string()), s.style, s.width, gnuplot_string(s.title));
    }
    if (plots.empty()) plots = "NaN notitle";
    script += "plot " + plots + "\n";
  }
  if (panels.size() > 1) script += "unset multiplot\n";
  script += "set output\n";
  const fs::path script_path = dir.path / "plot.gp";
  {
    std::ofstream sf(script_path);
    sf << script;
    sf.close();
    if (!sf) throw InputError(fmt::format("--plot: cannot write a temporary script in {}", echo(dir.path.string())));
  }
  const int rc = run_gnuplot(script_path, dir.path / "log");
  if (rc == 127) throw InputError("--plot needs gnuplot (apt-get install gnuplot-nox)");
  const std::string log = read_all(dir.path / "log");
  if (rc != 0) throw InputError(fmt::format("--plot: gnuplot failed for '{}': {}", echo(path), gnuplot_reason(log)));
  std::error_code ec;
  if (!fs::is_regular_file(image, ec) || fs::file_size(image, ec) == 0)
    throw InputError(fmt::format("--plot: gnuplot wrote no image for '{}': {}", echo(path), gnuplot_reason(log)));
  return read_all(image);
}

void plot(const std::vector<Panel>& panels, const std::string& path, int width, int height_per_panel) {
  OutputSet out;
  plot(out, panels, path, width, height_per_panel);
  out.commit(nullptr);
}

void plot(OutputSet& outputs, const std::vector<Panel>& panels, const std::string& path, int width,
          int height_per_panel) {
  check_plot_path(path);
  outputs.add(path, render(panels, path, width, height_per_panel), "--plot");
}

void plot_heatmap(const Panel& panel, const Heatmap& heatmap, const std::string& path, int width, int height) {
  check_plot_path(path);
  OutputSet out;
  out.add(path, render({panel}, path, width, height, &heatmap), "--plot");
  out.commit(nullptr);
}

}  // namespace wncs::cli::render
