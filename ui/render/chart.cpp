#include "ui/render/chart.h"

#include "ui/render/png_writer.h"

// stb_easy_font is header-only with static functions, not all of them used here.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#include <stb_easy_font.h>
#pragma GCC diagnostic pop

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace derg::ui {

namespace {

constexpr int kTextScale = 2;  // stb_easy_font glyphs are about 7 px high: drawn twice as large
constexpr int kLineHeight = 9 * kTextScale;
constexpr int kMarginLeft = 78, kMarginRight = 16, kMarginTop = 48, kMarginBottom = 52;

struct Canvas {
  int w = 0, h = 0;
  std::vector<unsigned char> px;
  void put(int x, int y, const Rgb& c) {
    if (x < 0 || y < 0 || x >= w || y >= h) return;
    unsigned char* p = &px[(static_cast<std::size_t>(y) * w + x) * 3];
    p[0] = c[0];
    p[1] = c[1];
    p[2] = c[2];
  }
  void rect(int x0, int y0, int x1, int y1, const Rgb& c) {
    for (int y = std::max(0, y0); y < std::min(h, y1); ++y)
      for (int x = std::max(0, x0); x < std::min(w, x1); ++x) put(x, y, c);
  }
  void disc(double cx, double cy, double r, const Rgb& c, double inner = -1) {
    for (int y = static_cast<int>(cy - r - 1); y <= static_cast<int>(cy + r + 1); ++y)
      for (int x = static_cast<int>(cx - r - 1); x <= static_cast<int>(cx + r + 1); ++x) {
        const double d = std::hypot(x + 0.5 - cx, y + 0.5 - cy);
        if (d <= r && d >= inner) put(x, y, c);
      }
  }
  // A line of the given width; dashed: 8 px on, 6 px off.
  void line(double x0, double y0, double x1, double y1, double width, const Rgb& c, bool dashed = false) {
    const double len = std::hypot(x1 - x0, y1 - y0);
    const int n = std::max(1, static_cast<int>(len * 2));
    for (int k = 0; k <= n; ++k) {
      const double s = len * k / n;
      if (dashed && std::fmod(s, 14.0) > 8.0) continue;
      const double f = static_cast<double>(k) / n;
      disc(x0 + f * (x1 - x0), y0 + f * (y1 - y0), 0.5 * width, c);
    }
  }
  // Text with its top-left corner at (x, y).
  void text(int x, int y, const std::string& s, const Rgb& c) {
    static thread_local std::vector<char> buf(1 << 18);
    std::string t = s;
    unsigned char col[4] = {c[0], c[1], c[2], 255};
    const int quads = stb_easy_font_print(0, 0, t.data(), col, buf.data(), static_cast<int>(buf.size()));
    const float* v = reinterpret_cast<const float*>(buf.data());
    for (int q = 0; q < quads; ++q) {
      const float* a = v + q * 16;  // 4 vertices × (x, y, z, rgba) = 16 floats
      const float qx0 = a[0], qy0 = a[1], qx1 = a[8], qy1 = a[9];
      rect(x + static_cast<int>(qx0 * kTextScale), y + static_cast<int>(qy0 * kTextScale),
           x + static_cast<int>(qx1 * kTextScale), y + static_cast<int>(qy1 * kTextScale), c);
    }
  }
  static int text_width(const std::string& s) {
    std::string t = s;
    return stb_easy_font_width(t.data()) * kTextScale;
  }
};

const Rgb kBlack{0, 0, 0}, kGrey{200, 200, 200}, kDark{90, 90, 90}, kWhite{255, 255, 255};

std::string tick_label(double v) {
  char b[32];
  if (v != 0 && (std::abs(v) >= 1e4 || std::abs(v) < 1e-2)) std::snprintf(b, sizeof b, "%.0e", v);
  else std::snprintf(b, sizeof b, "%g", v);
  return b;
}

// "Nice" linear ticks covering [lo, hi].
std::vector<double> linear_ticks(double lo, double hi) {
  const double span = hi - lo;
  const double raw = span / 5.0;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  std::vector<double> t;
  for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * span; v += step)
    t.push_back(std::abs(v) < 1e-12 ? 0 : v);
  return t;
}

void draw_panel(Canvas& cv, const ChartPanel& p, int ox, int oy, int pw, int ph) {
  const int x0 = ox + kMarginLeft, x1 = ox + pw - kMarginRight, y0 = oy + kMarginTop, y1 = oy + ph - kMarginBottom;
  // Data range.
  double xlo = 1e300, xhi = -1e300, ylo = 1e300, yhi = -1e300;
  for (const ChartSeries& s : p.series)
    for (std::size_t k = 0; k < s.x.size(); ++k) {
      if (!std::isfinite(s.y[k]) || (p.log_y && s.y[k] <= 0)) continue;
      xlo = std::min(xlo, s.x[k]);
      xhi = std::max(xhi, s.x[k]);
      ylo = std::min(ylo, s.y[k]);
      yhi = std::max(yhi, s.y[k]);
    }
  for (double t : p.x_ticks) {
    xlo = std::min(xlo, t);
    xhi = std::max(xhi, t);
  }
  if (!p.ref_label.empty()) {
    ylo = std::min(ylo, p.ref_y);
    yhi = std::max(yhi, p.ref_y);
  }
  if (p.y_max > p.y_min) {
    ylo = p.y_min;
    yhi = p.y_max;
  }
  if (xlo > xhi) xlo = 0, xhi = 1;
  if (ylo > yhi) ylo = 0, yhi = 1;
  auto fx = [&](double v) { return p.log_x ? std::log10(v) : v; };
  auto fy = [&](double v) { return p.log_y ? std::log10(v) : v; };
  double ax_lo = fx(xlo), ax_hi = fx(xhi), ay_lo = fy(ylo), ay_hi = fy(yhi);
  if (p.log_y) {
    ay_lo = std::floor(ay_lo);
    ay_hi = std::ceil(ay_hi);
  } else if (!(p.y_max > p.y_min)) {
    const double pad = 0.08 * std::max(ay_hi - ay_lo, 1e-9);
    ay_lo = ay_lo >= 0 && ay_lo - pad < 0 ? 0 : ay_lo - pad;
    ay_hi += pad;
  }
  if (ay_hi <= ay_lo) ay_hi = ay_lo + 1;
  const double xpad = 0.06 * std::max(ax_hi - ax_lo, 1e-9);
  ax_lo -= xpad;
  ax_hi += xpad;
  auto sx = [&](double v) { return x0 + (fx(v) - ax_lo) / (ax_hi - ax_lo) * (x1 - x0); };
  auto sy = [&](double v) { return y1 - (fy(v) - ay_lo) / (ay_hi - ay_lo) * (y1 - y0); };
  // Grid and ticks.
  std::vector<double> yt;
  if (p.log_y)
    for (int e = static_cast<int>(ay_lo); e <= static_cast<int>(ay_hi); ++e) yt.push_back(std::pow(10.0, e));
  else yt = linear_ticks(ay_lo, ay_hi);
  for (double v : yt) {
    const double y = sy(v);
    cv.line(x0, y, x1, y, 1, kGrey);
    const std::string l = tick_label(v);
    cv.text(x0 - 8 - Canvas::text_width(l), static_cast<int>(y) - kLineHeight / 2 + 2, l, kDark);
  }
  std::vector<double> xt = p.x_ticks.empty() ? linear_ticks(xlo, xhi) : p.x_ticks;
  for (double v : xt) {
    const double x = sx(v);
    cv.line(x, y0, x, y1, 1, kGrey);
    const std::string l = tick_label(v);
    cv.text(static_cast<int>(x) - Canvas::text_width(l) / 2, y1 + 6, l, kDark);
  }
  cv.rect(x0, y0, x1 + 1, y0 + 1, kBlack);
  cv.rect(x0, y1, x1 + 1, y1 + 1, kBlack);
  cv.rect(x0, y0, x0 + 1, y1 + 1, kBlack);
  cv.rect(x1, y0, x1 + 1, y1 + 1, kBlack);
  // Reference line.
  if (!p.ref_label.empty()) {
    const double y = sy(p.ref_y);
    cv.line(x0, y, x1, y, 2, Rgb{200, 0, 0}, true);
    cv.text(x1 - 4 - Canvas::text_width(p.ref_label), static_cast<int>(y) - kLineHeight, p.ref_label, Rgb{200, 0, 0});
  }
  // Series.
  for (const ChartSeries& s : p.series) {
    for (std::size_t k = 0; k + 1 < s.x.size(); ++k)
      if (std::isfinite(s.y[k]) && std::isfinite(s.y[k + 1]))
        cv.line(sx(s.x[k]), sy(s.y[k]), sx(s.x[k + 1]), sy(s.y[k + 1]), 2.5, s.color, s.dashed);
    for (std::size_t k = 0; k < s.x.size(); ++k) {
      if (!std::isfinite(s.y[k])) continue;
      const bool hollow = k < s.hollow.size() && s.hollow[k];
      cv.disc(sx(s.x[k]), sy(s.y[k]), 6, s.color, hollow ? 3.5 : -1);
      if (hollow) cv.disc(sx(s.x[k]), sy(s.y[k]), 3.4, kWhite);
    }
  }
  cv.text(x0, oy + 8, p.title, kBlack);
  cv.text(x0, oy + 8 + kLineHeight, p.y_label, kDark);
  cv.text((x0 + x1) / 2 - Canvas::text_width(p.x_label) / 2, y1 + 8 + kLineHeight, p.x_label, kDark);
}

}  // namespace

std::vector<unsigned char> render_chart(const ChartFigure& f, int& width, int& height) {
  const int cols = std::max(1, f.columns);
  const int rows = (static_cast<int>(f.panels.size()) + cols - 1) / cols;
  // Legend: unique series names with their colour and dash.
  std::vector<const ChartSeries*> legend;
  for (const ChartPanel& p : f.panels)
    for (const ChartSeries& s : p.series)
      if (std::none_of(legend.begin(), legend.end(), [&](const ChartSeries* l) { return l->name == s.name; }))
        legend.push_back(&s);
  const int header = 16 + kLineHeight * (2 + static_cast<int>(f.notes.size())) + 8;
  Canvas cv;
  cv.w = cols * f.panel_width;
  cv.h = header + rows * f.panel_height;
  cv.px.assign(static_cast<std::size_t>(cv.w) * cv.h * 3, 255);
  cv.text(16, 12, f.title, kBlack);
  int y = 12 + kLineHeight;
  for (const std::string& n : f.notes) {
    cv.text(16, y, n, kDark);
    y += kLineHeight;
  }
  int x = 16;
  for (const ChartSeries* s : legend) {
    cv.line(x, y + 7, x + 36, y + 7, 3, s->color, s->dashed);
    cv.disc(x + 18, y + 7, 5, s->color);
    cv.text(x + 44, y, s->name, kBlack);
    x += 44 + Canvas::text_width(s->name) + 28;
  }
  for (std::size_t k = 0; k < f.panels.size(); ++k) {
    const int c = static_cast<int>(k) % cols, r = static_cast<int>(k) / cols;
    draw_panel(cv, f.panels[k], c * f.panel_width, header + r * f.panel_height, f.panel_width, f.panel_height);
  }
  width = cv.w;
  height = cv.h;
  return std::move(cv.px);
}

Error write_chart_png(const std::string& path, const ChartFigure& f) {
  int w = 0, h = 0;
  const std::vector<unsigned char> px = render_chart(f, w, h);
  return write_png(path, w, h, px.data());
}

}  // namespace derg::ui
