#include "uvs/report/Plot.h"

#include <mgl2/mgl.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <stdexcept>

namespace uvs::report {

namespace {

const char* const kAutoColours[] = {"b", "r", "G", "m", "c", "q", "k", "n", "p", "h", "e", "u"};

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool valid() const { return lo <= hi; }
};

// Expands [lo, hi] by a margin, and a degenerate range to a unit one.
void pad(Range& r, bool log) {
  if (!r.valid()) {
    r.lo = log ? 1e-3 : 0.0;
    r.hi = 1.0;
    return;
  }
  if (log) {
    r.lo /= 2.0;
    r.hi *= 2.0;
    return;
  }
  const double span = r.hi - r.lo;
  const double m = span > 0.0 ? 0.05 * span : std::max(1e-9, 0.1 * std::abs(r.hi));
  r.lo -= m;
  r.hi += m;
}

mglData toData(const std::vector<double>& v) {
  mglData d(static_cast<long>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) d.a[i] = v[i];
  return d;
}

void drawAxes(mglGraph& gr, const Axes& ax) {
  Range rx, ry;
  for (const Curve& c : ax.curves) {
    for (double x : c.x) rx.add(x);
    for (double y : c.y)
      if (!ax.log_y || y > 0.0) ry.add(y);
  }
  if (ax.image_frame) {
    rx.add(0.0);
    rx.add(ax.image_width);
    ry.add(0.0);
    ry.add(ax.image_height);
  }
  pad(rx, false);
  pad(ry, ax.log_y);
  if (ax.range) {
    rx.lo = (*ax.range)[0];
    rx.hi = (*ax.range)[1];
    ry.lo = (*ax.range)[2];
    ry.hi = (*ax.range)[3];
  }
  gr.SetTuneTicks(0);  // plain tick labels, no common factor
  if (ax.image_frame) {
    gr.Aspect((rx.hi - rx.lo) / (ry.hi - ry.lo), 1.0);  // square pixels
    gr.SetRanges(rx.lo, rx.hi, ry.hi, ry.lo);  // v downwards, as in an image
  }
  else
    gr.SetRanges(rx.lo, rx.hi, ry.lo, ry.hi);
  if (ax.log_y) gr.SetFunc("", "lg(y)");
  if (!ax.title.empty()) gr.Title(ax.title.c_str(), "", -1.4);
  gr.Axis();
  gr.Grid("xy", "h:");
  gr.Box();
  if (!ax.xlabel.empty()) gr.Label('x', ax.xlabel.c_str(), 0);
  if (!ax.ylabel.empty()) gr.Label('y', ax.ylabel.c_str(), 0);

  if (ax.image_frame) {
    // The border, clipped to the shown range (MathGL does not cut primitives).
    const double w = ax.image_width, h = ax.image_height;
    const double x0 = std::max(0.0, rx.lo), x1 = std::min(w, rx.hi), y0 = std::max(0.0, ry.lo), y1 = std::min(h, ry.hi);
    auto inX = [&](double x) { return x >= rx.lo && x <= rx.hi; };
    auto inY = [&](double y) { return y >= ry.lo && y <= ry.hi; };
    if (x0 < x1) {
      if (inY(0)) gr.Line(mglPoint(x0, 0), mglPoint(x1, 0), "k-2");
      if (inY(h)) gr.Line(mglPoint(x0, h), mglPoint(x1, h), "k-2");
    }
    if (y0 < y1) {
      if (inX(0)) gr.Line(mglPoint(0, y0), mglPoint(0, y1), "k-2");
      if (inX(w)) gr.Line(mglPoint(w, y0), mglPoint(w, y1), "k-2");
    }
  }
  for (double x : ax.vertical_lines) gr.Line(mglPoint(x, ry.lo), mglPoint(x, ry.hi), "k|2");

  bool any_label = false;
  std::size_t index = 0;
  for (const Curve& c : ax.curves) {
    if (c.x.size() != c.y.size() || c.x.empty()) continue;
    std::string style = c.style.empty() ? std::string(kAutoColours[index % 12]) + "-2" : c.style;
    ++index;
    const mglData x = toData(c.x), y = toData(c.y);
    if (c.label.empty()) {
      gr.Plot(x, y, style.c_str());
    } else {
      gr.Plot(x, y, style.c_str());
      gr.AddLegend(c.label.c_str(), style.c_str());
      any_label = true;
    }
  }
  if (ax.legend && any_label) gr.Legend(ax.legend_corner, "#");
  if (ax.log_y) gr.SetFunc("", "");
}

// Figures render on the calling thread alone. MathGL's drawing is full of small OpenMP parallel regions
// that take the default team size; between them libgomp's workers spin (OMP_WAIT_POLICY is active by
// default for a while after each region), and with every core busy (runs side by side, a study, a build)
// that spinning doubled a run's time. The figures are small: one thread draws them about as fast, and
// nothing is left spinning. The guard restores the calling thread's team size afterwards.
class OneOpenMpThread {
 public:
#ifdef _OPENMP
  OneOpenMpThread() : previous_(omp_get_max_threads()) { omp_set_num_threads(1); }
  ~OneOpenMpThread() { omp_set_num_threads(previous_); }

 private:
  int previous_;
#endif
};

}  // namespace

Axes lineAxes(std::string title, std::string xlabel, std::string ylabel, bool log_y) {
  Axes a;
  a.title = std::move(title);
  a.xlabel = std::move(xlabel);
  a.ylabel = std::move(ylabel);
  a.log_y = log_y;
  return a;
}

Axes imageAxes(std::string title, double width, double height) {
  Axes a = lineAxes(std::move(title), "u (px)", "v (px)");
  a.image_frame = true;
  a.image_width = width;
  a.image_height = height;
  a.legend = false;
  return a;
}

void savePng(const Axes& single, const std::filesystem::path& file, int width_px, int height_px) {
  Figure f;
  f.width_px = width_px;
  f.height_px = height_px;
  f.panels.push_back(single);
  savePng(f, file);
}

void savePng(const Figure& figure, const std::filesystem::path& file) {
  const OneOpenMpThread one_thread;
  mglGraph gr(0, figure.width_px, figure.height_px);
  gr.SetFontSize(figure.panels.size() > 1 ? 2.6 : 3.0);
  const int cols = std::max(1, figure.columns);
  const int rows = static_cast<int>((figure.panels.size() + static_cast<std::size_t>(cols) - 1) /
                                    static_cast<std::size_t>(cols));
  for (std::size_t i = 0; i < figure.panels.size(); ++i) {
    gr.SubPlot(cols, std::max(1, rows), static_cast<int>(i), "<_");
    gr.ClearLegend();
    drawAxes(gr, figure.panels[i]);
  }
  gr.WritePNG(file.string().c_str(), "", false);
  std::ifstream check(file);
  if (!check) throw std::runtime_error("cannot write figure " + file.string());
}

}  // namespace uvs::report

namespace uvs::report {

void savePng(const Scene3& sc, const std::filesystem::path& file) {
  const OneOpenMpThread one_thread;
  mglGraph gr(0, sc.width_px, sc.height_px);
  gr.SetFontSize(2.6);
  Range rx, ry, rz;
  for (const Curve3& c : sc.curves) {
    for (double v : c.x) rx.add(v);
    for (double v : c.y) ry.add(v);
    for (double v : c.z) rz.add(v);
  }
  for (const Sphere& s : sc.spheres) {
    rx.add(s.x - s.radius), rx.add(s.x + s.radius);
    ry.add(s.y - s.radius), ry.add(s.y + s.radius);
    rz.add(s.z - s.radius), rz.add(s.z + s.radius);
  }
  // Equal scales on the three axes: one cube around the data.
  const double span = std::max({rx.hi - rx.lo, ry.hi - ry.lo, rz.hi - rz.lo, 1e-9}) * 0.55;
  const double cx = 0.5 * (rx.lo + rx.hi), cy = 0.5 * (ry.lo + ry.hi), cz = 0.5 * (rz.lo + rz.hi);
  gr.SetTuneTicks(0);
  if (!sc.title.empty()) gr.Title(sc.title.c_str(), "", -1.4);
  gr.Rotate(sc.elevation_deg, sc.azimuth_deg);
  gr.SetRanges(cx - span, cx + span, cy - span, cy + span, cz - span, cz + span);
  gr.Axis();
  gr.Grid("xyz", "h:");
  gr.Box();
  gr.Label('x', sc.xlabel.c_str(), 0);
  gr.Label('y', sc.ylabel.c_str(), 0);
  gr.Label('z', sc.zlabel.c_str(), 0);
  gr.Alpha(true);
  gr.SetAlphaDef(0.35);
  for (const Sphere& s : sc.spheres) gr.Sphere(mglPoint(s.x, s.y, s.z), s.radius, s.colour.c_str());
  gr.Alpha(false);
  bool any_label = false;
  std::size_t index = 0;
  for (const Curve3& c : sc.curves) {
    if (c.x.empty() || c.x.size() != c.y.size() || c.x.size() != c.z.size()) continue;
    const std::string style = c.style.empty() ? std::string(kAutoColours[index % 12]) + "-2" : c.style;
    ++index;
    gr.Plot(toData(c.x), toData(c.y), toData(c.z), style.c_str());
    if (!c.label.empty()) {
      gr.AddLegend(c.label.c_str(), style.c_str());
      any_label = true;
    }
  }
  if (any_label) gr.Legend(0, "#");
  gr.WritePNG(file.string().c_str(), "", false);
  std::ifstream check(file);
  if (!check) throw std::runtime_error("cannot write figure " + file.string());
}

}  // namespace uvs::report
