// The CPU chart rasteriser behind `derg bench --compare dmpc --plot`: series colours, the
// reference line and the text land in the image, and the PNG is written.
#include "ui/render/chart.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

namespace derg::ui {
namespace {

int count_colour(const std::vector<unsigned char>& px, const Rgb& c) {
  int k = 0;
  for (std::size_t i = 0; i + 2 < px.size(); i += 3) k += px[i] == c[0] && px[i + 1] == c[1] && px[i + 2] == c[2];
  return k;
}

TEST(Chart, DrawsSeriesReferenceLineAndText) {
  ChartFigure f;
  f.title = "title";
  f.columns = 2;
  ChartPanel p;
  p.title = "panel";
  p.log_x = true;
  p.x_ticks = {8, 16, 32};
  p.ref_y = 0.3;
  p.ref_label = "2R";
  ChartSeries a;
  a.name = "a";
  a.color = {10, 20, 250};
  a.x = {8, 16, 32};
  a.y = {0.4, 0.45, 0.5};
  a.hollow = {false, false, true};
  p.series.push_back(a);
  f.panels = {p, p, p};  // two rows
  int w = 0, h = 0;
  const std::vector<unsigned char> px = render_chart(f, w, h);
  EXPECT_EQ(w, 2 * f.panel_width);
  EXPECT_GT(h, 2 * f.panel_height);
  ASSERT_EQ(px.size(), static_cast<std::size_t>(w) * h * 3);
  EXPECT_GT(count_colour(px, a.color), 300);         // lines and markers
  EXPECT_GT(count_colour(px, Rgb{200, 0, 0}), 200);  // the dashed reference line
  EXPECT_GT(count_colour(px, Rgb{0, 0, 0}), 2000);   // axes and titles
  const std::string path = (std::filesystem::temp_directory_path() / "derg_test_chart.png").string();
  ASSERT_TRUE(write_chart_png(path, f).ok());
  EXPECT_GT(std::filesystem::file_size(path), 1000u);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace derg::ui
