#pragma once
// Plots for people: gnuplot (Debian gnuplot-nox) renders SVG or PNG, chosen by the file extension.
// The image is written to a temporary file and renamed into place, so a failure leaves nothing behind.
#include <optional>
#include <string>
#include <vector>

namespace wncs::cli::render {

struct Series {
  std::string title;
  std::vector<double> x, y;
  std::string style = "lines";  ///< gnuplot "with" clause: lines, points, steps, linespoints
  int width = 2;                ///< line width
};

struct Marker {
  double at;           ///< x (vertical marker) or y (horizontal marker)
  std::string label;
};

/// A colour map z(x_i, y_j) on a regular grid, drawn under a panel's series (gnuplot "with image");
/// z[i][j], i over x.
struct Heatmap {
  std::vector<double> x, y;
  std::vector<std::vector<double>> z;
  std::string cblabel;
  std::optional<double> cbmin, cbmax;
  std::string palette = "rgb 33,13,10";  ///< gnuplot "set palette" arguments
};

struct Panel {
  std::string title, xlabel, ylabel;
  std::vector<Series> series;
  std::vector<Marker> vlines, hlines;
  bool logx = false;
  std::optional<double> ymin, ymax, xmin, xmax;
};

/// Render one or more stacked panels to `path` (.svg or .png). Throws InputError for another
/// extension, a missing gnuplot, or a gnuplot failure.
void plot(const std::vector<Panel>& panels, const std::string& path, int width = 900, int height_per_panel = 420);

/// One panel with a heat map under its series (e.g. a stability boundary over the map), same rules as plot().
void plot_heatmap(const Panel& panel, const Heatmap& heatmap, const std::string& path, int width = 900, int height = 600);

}  // namespace wncs::cli::render
