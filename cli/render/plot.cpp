#include "render/plot.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "wncs/core/error.hpp"

namespace wncs::cli::render {

namespace fs = std::filesystem;

namespace {
std::string quote(const std::string& s) {
  std::string q = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') q += '\\';
    q += c;
  }
  return q + "\"";
}

void render(const std::vector<Panel>& panels, const std::string& path, int width, int height_per_panel, const Heatmap* heat) {
  const std::string ext = fs::path(path).extension().string();
  std::string term;
  const int height = height_per_panel * static_cast<int>(panels.size());
  if (ext == ".svg") term = fmt::format("svg size {},{} dynamic enhanced font 'Helvetica,12' background '#ffffff'", width, height);
  else if (ext == ".png") term = fmt::format("pngcairo size {},{} enhanced font 'Helvetica,10'", width, height);
  else throw InputError(fmt::format("--plot: '{}' must end in .svg or .png", path));
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0)
    throw InputError("--plot needs gnuplot (apt-get install gnuplot-nox)");

  char tmpl[] = "/tmp/wncs-plot-XXXXXX";
  if (!::mkdtemp(tmpl)) throw InputError("--plot: cannot create a temporary folder");
  const fs::path dir(tmpl);
  const fs::path target = fs::absolute(path);
  const fs::path tmp_out = target.parent_path() / (target.filename().string() + fmt::format(".tmp{}", ::getpid()) + ext);

  std::string script = fmt::format("set terminal {}\nset output {}\nset grid\nset key outside right top\n", term,
                                   quote(tmp_out.string()));
  if (panels.size() > 1) script += fmt::format("set multiplot layout {},1\n", panels.size());
  int file_no = 0;
  for (const auto& p : panels) {
    script += "unset arrow\nunset label\nunset logscale\nset autoscale\n";
    script += fmt::format("set title {}\nset xlabel {}\nset ylabel {}\n", quote(p.title), quote(p.xlabel), quote(p.ylabel));
    if (p.logx) script += "set logscale x\n";
    if (p.xmin || p.xmax)
      script += fmt::format("set xrange [{}:{}]\n", p.xmin ? fmt::format("{}", *p.xmin) : "*", p.xmax ? fmt::format("{}", *p.xmax) : "*");
    if (p.ymin || p.ymax)
      script += fmt::format("set yrange [{}:{}]\n", p.ymin ? fmt::format("{}", *p.ymin) : "*", p.ymax ? fmt::format("{}", *p.ymax) : "*");
    for (const auto& m : p.vlines) {
      script += fmt::format("set arrow from {0},graph 0 to {0},graph 1 nohead dt 2 lw 1.5 lc rgb '#cc0000'\n", m.at);
      script += fmt::format("set label {} at {},graph 0.95 left offset 0.5,0 textcolor rgb '#cc0000'\n", quote(m.label), m.at);
    }
    for (const auto& m : p.hlines) {
      script += fmt::format("set arrow from graph 0,first {0} to graph 1,first {0} nohead dt 3 lw 1 lc rgb '#444444'\n", m.at);
      if (!m.label.empty())
        script += fmt::format("set label {} at graph 0.01,first {} left offset 0,0.6 textcolor rgb '#444444'\n", quote(m.label), m.at);
    }
    std::string plots;
    if (heat && &p == &panels.front()) {
      const auto& h = *heat;
      const fs::path data = dir / fmt::format("d{}.dat", file_no++);
      std::ofstream out(data);
      for (std::size_t i = 0; i < h.x.size() && i < h.z.size(); ++i) {
        for (std::size_t j = 0; j < h.y.size() && j < h.z[i].size(); ++j)
          out << fmt::format("{:.10g} {:.10g} {:.10g}\n", h.x[i], h.y[j], h.z[i][j]);
        out << "\n";
      }
      script += fmt::format("set cblabel {}\nset cbrange [{}:{}]\nset palette {}\n", quote(h.cblabel),
                            h.cbmin ? fmt::format("{}", *h.cbmin) : "*", h.cbmax ? fmt::format("{}", *h.cbmax) : "*", h.palette);
      plots += fmt::format("{} using 1:2:3 with image notitle", quote(data.string()));
    }
    for (const auto& s : p.series) {
      const fs::path data = dir / fmt::format("d{}.dat", file_no++);
      std::ofstream out(data);
      for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) out << fmt::format("{:.10g} {:.10g}\n", s.x[i], s.y[i]);
      if (s.x.empty()) out << "nan nan\n";
      plots += fmt::format("{}{} using 1:2 with {} lw {} title {}", plots.empty() ? "" : ", ", quote(data.string()), s.style,
                           s.width, quote(s.title));
    }
    if (plots.empty()) plots = "NaN notitle";
    script += "plot " + plots + "\n";
  }
  if (panels.size() > 1) script += "unset multiplot\n";
  script += "set output\n";
  const fs::path script_path = dir / "plot.gp";
  { std::ofstream(script_path) << script; }
  const int rc = std::system(fmt::format("gnuplot {} >{} 2>&1", quote(script_path.string()), quote((dir / "log").string())).c_str());
  std::error_code ec;
  if (rc != 0) {
    std::ifstream log(dir / "log");
    std::string first;
    std::getline(log, first);
    fs::remove(tmp_out, ec);
    fs::remove_all(dir, ec);
    throw InputError(fmt::format("--plot: gnuplot failed for '{}': {}", path, first));
  }
  fs::rename(tmp_out, target, ec);
  fs::remove_all(dir, ec);
  if (ec) throw InputError(fmt::format("--plot: cannot write '{}': {}", path, ec.message()));
}


}  // namespace

void plot(const std::vector<Panel>& panels, const std::string& path, int width, int height_per_panel) {
  render(panels, path, width, height_per_panel, nullptr);
}

void plot_heatmap(const Panel& panel, const Heatmap& heatmap, const std::string& path, int width, int height) {
  render({panel}, path, width, height, &heatmap);
}

}  // namespace wncs::cli::render
