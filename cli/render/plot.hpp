#pragma once
// Plots for people: gnuplot (Debian gnuplot-nox) renders SVG, PNG or PDF, chosen by the file extension.
// No user text reaches gnuplot as code: gnuplot runs without a shell on a script in a private
// temporary folder, writes its image there, and every string (titles, labels, series names) is a
// single-quoted gnuplot string with quotes doubled and control characters replaced (gnuplot expands
// backquotes and macros only outside single quotes). The image is then written to the user's path
// through the one file writer (lib/core output.hpp), so a failure leaves nothing behind.
#include <optional>
#include <string>
#include <vector>

namespace wncs {
class OutputSet;
}

namespace wncs::cli::render {

struct Series {
  std::string title;
  std::vector<double> x, y;
  std::string style = "lines";  ///< gnuplot "with" clause: lines, points, steps, linespoints
  int width = 2;                ///< line width
};

struct Marker {
  double at;  ///< x (vertical marker) or y (horizontal marker)
  std::string label;
};

/// A heat map drawn under a panel's series (e.g. a spectral radius over two parameters). The palette is
/// ours (a fixed gnuplot "set palette" argument list), never user text.
struct Heatmap {
  std::vector<double> x, y;
  std::vector<std::vector<double>> z;  ///< z[i][j] at (x[i], y[j])
  std::string cblabel;
  std::optional<double> cbmin, cbmax;
  std::string palette = "rgb 33,13,10";
};

struct Panel {
  std::string title, xlabel, ylabel;
  std::vector<Series> series;
  std::vector<Marker> vlines, hlines;
  bool logx = false;
  std::optional<double> ymin, ymax, xmin, xmax;
};

/// `s` as a gnuplot single-quoted string literal that gnuplot reads as text only.
std::string gnuplot_string(const std::string& s);

/// Throws InputError unless `path` ends in .svg, .png or .pdf and can be written (output.hpp).
void check_plot_path(const std::string& path);

/// The image bytes of the stacked panels in the format of `path`'s extension. Throws InputError for
/// another extension, a missing gnuplot, or a gnuplot failure (with gnuplot's own message).
std::string render(const std::vector<Panel>& panels, const std::string& path, int width = 900,
                   int height_per_panel = 420, const Heatmap* heatmap = nullptr);

/// Render and write to `path` (.svg, .png or .pdf).
void plot(const std::vector<Panel>& panels, const std::string& path, int width = 900, int height_per_panel = 420);

/// Render and stage into `outputs` (committed by the caller with the run's other outputs).
void plot(OutputSet& outputs, const std::vector<Panel>& panels, const std::string& path, int width = 900,
          int height_per_panel = 420);

/// One panel with a heat map under its series, same rules as plot().
void plot_heatmap(const Panel& panel, const Heatmap& heatmap, const std::string& path, int width = 900,
                  int height = 600);

}  // namespace wncs::cli::render
