// Small line charts rasterised on the CPU and written as PNG (no GL context needed): the plot
// of `derg bench --compare dmpc`. Panels in a grid, each with its axes (linear or log), series
// as lines with markers (filled, or hollow for a value that is a bound, not a measurement), an
// optional horizontal reference line, and one legend for the whole figure. Text is drawn with
// stb_easy_font (libstb).
#pragma once

#include "core/common/error.h"

#include <array>
#include <string>
#include <vector>

namespace derg::ui {

using Rgb = std::array<unsigned char, 3>;

struct ChartSeries {
  std::string name;  // legend entry (series of the same name in several panels share one entry)
  Rgb color{0, 0, 0};
  bool dashed = false;
  std::vector<double> x, y;
  std::vector<bool> hollow;  // per point: drawn hollow (a bound); empty: all filled
};

struct ChartPanel {
  std::string title, x_label, y_label;
  bool log_x = false, log_y = false;
  std::vector<double> x_ticks;  // tick positions on x (empty: chosen from the data)
  std::vector<ChartSeries> series;
  double ref_y = 0.0;  // a horizontal reference line at this y when ref_label is not empty
  std::string ref_label;
  double y_min = 0.0, y_max = 0.0;  // y range (equal: from the data)
};

struct ChartFigure {
  std::string title;
  std::vector<std::string> notes;  // lines under the title
  int columns = 3;
  int panel_width = 460, panel_height = 300;  // pixels
  std::vector<ChartPanel> panels;
};

// Renders the figure into an RGB8 image (rows top first); its size in width and height.
std::vector<unsigned char> render_chart(const ChartFigure& f, int& width, int& height);
// Renders and writes the figure to `path` (PNG); an error naming the path on failure.
Error write_chart_png(const std::string& path, const ChartFigure& f);

}  // namespace derg::ui
