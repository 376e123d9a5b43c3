// A small SVG writer for eval_ate's plots: line charts (top view, error over time) and
// boxplots. No dependency beyond the standard library.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>

#include "semslam/eval/trajectory_report.h"

namespace semslam::eval {
namespace {

constexpr double kWidth = 800, kHeight = 560;
constexpr double kLeft = 80, kRight = 180, kTop = 40, kBottom = 60;
constexpr double kPlotRight = kWidth - kRight;  // the legend starts right of this
// Legend text: about this many pixels per character at font-size 12 (sans-serif, average glyph).
constexpr double kCharWidth = 7.2;
const char* const kPalette[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd",
                                "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};

std::string Escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '&':
        o += "&amp;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

// What `ostream << v` writes at precision 6 (printf's "%.6g", which std::to_chars with
// chars_format::general and precision 6 reproduces), without a stream per number.
std::string F(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::general, 6);
  return std::string(buf, r.ptr);
}

// "Nice" tick step for a range (1, 2, 5 x 10^k).
double TickStep(double range, int target = 6) {
  if (!(range > 0)) return 1;
  const double raw = range / target;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  const double m = raw / p;
  return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
}

struct Frame {
  double x0, x1, y0, y1;  // data range
  double px(double x) const { return kLeft + (x - x0) / (x1 - x0) * (kWidth - kLeft - kRight); }
  double py(double y) const { return kHeight - kBottom - (y - y0) / (y1 - y0) * (kHeight - kTop - kBottom); }
};

// The chart's width: the plot area is fixed, the legend column grows with its longest label so
// that no label is clipped (800 px when every label fits the default 180 px column).
double ChartWidth(const std::vector<std::string>& labels) {
  size_t longest = 0;
  for (const auto& l : labels) longest = std::max(longest, l.size());
  return std::max(kWidth, std::ceil(kPlotRight + 12 + 30 + kCharWidth * static_cast<double>(longest) + 10));
}

void Header(std::ostringstream& o, const std::string& title, double width = kWidth) {
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << kHeight
    << "\" viewBox=\"0 0 " << width << " " << kHeight << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << width / 2 << "\" y=\"24\" text-anchor=\"middle\" font-size=\"16\">" << Escape(title)
    << "</text>\n";
}

void Axes(std::ostringstream& o, const Frame& f, const std::string& xl, const std::string& yl, bool x_ticks = true) {
  o << "<rect x=\"" << kLeft << "\" y=\"" << kTop << "\" width=\"" << kWidth - kLeft - kRight << "\" height=\""
    << kHeight - kTop - kBottom << "\" fill=\"none\" stroke=\"black\"/>\n";
  if (x_ticks) {
    const double sx = TickStep(f.x1 - f.x0);
    for (double x = std::ceil(f.x0 / sx) * sx; x <= f.x1 + 1e-9 * sx; x += sx) {
      o << "<line x1=\"" << F(f.px(x)) << "\" y1=\"" << kHeight - kBottom << "\" x2=\"" << F(f.px(x)) << "\" y2=\""
        << kTop << "\" stroke=\"#e0e0e0\"/>\n<text x=\"" << F(f.px(x)) << "\" y=\"" << kHeight - kBottom + 16
        << "\" text-anchor=\"middle\">" << F(std::abs(x) < 1e-12 * sx ? 0.0 : x) << "</text>\n";
    }
  }
  const double sy = TickStep(f.y1 - f.y0);
  for (double y = std::ceil(f.y0 / sy) * sy; y <= f.y1 + 1e-9 * sy; y += sy) {
    o << "<line x1=\"" << kLeft << "\" y1=\"" << F(f.py(y)) << "\" x2=\"" << kWidth - kRight << "\" y2=\"" << F(f.py(y))
      << "\" stroke=\"#e0e0e0\"/>\n<text x=\"" << kLeft - 6 << "\" y=\"" << F(f.py(y) + 4) << "\" text-anchor=\"end\">"
      << F(std::abs(y) < 1e-12 * sy ? 0.0 : y) << "</text>\n";
  }
  o << "<text x=\"" << (kLeft + kWidth - kRight) / 2 << "\" y=\"" << kHeight - 16 << "\" text-anchor=\"middle\">"
    << Escape(xl) << "</text>\n<text x=\"18\" y=\"" << (kTop + kHeight - kBottom) / 2
    << "\" text-anchor=\"middle\" transform=\"rotate(-90 18 " << (kTop + kHeight - kBottom) / 2 << ")\">" << Escape(yl)
    << "</text>\n";
}

const char* DashAttribute(bool dashed, bool dotted) {
  return dotted ? " stroke-dasharray=\"2,3\"" : dashed ? " stroke-dasharray=\"6,3\"" : "";
}

void LegendEntry(std::ostringstream& o, size_t k, const std::string& label, const std::string& color, bool dashed,
                 bool dotted = false) {
  const double y = kTop + 14 + 18 * static_cast<double>(k);
  const double x = kWidth - kRight + 12;
  o << "<line x1=\"" << x << "\" y1=\"" << y << "\" x2=\"" << x + 24 << "\" y2=\"" << y << "\" stroke=\"" << color
    << "\" stroke-width=\"2\"" << DashAttribute(dashed, dotted) << "/>\n<text x=\"" << x + 30 << "\" y=\"" << y + 4
    << "\">" << Escape(label) << "</text>\n";
}

// One polyline per run of finite points (a non-finite point breaks the line), thinned to about
// 4000 vertices per series.
void Polylines(std::ostringstream& o, const Frame& f, const SvgSeries& s, const std::string& color) {
  const size_t stride = std::max<size_t>(1, s.points.size() / 4000);
  const std::string open = "<polyline fill=\"none\" stroke=\"" + color + "\" stroke-width=\"1.5\"" +
                           DashAttribute(s.dashed, s.dotted) + " points=\"";
  bool in_line = false, broken = false;
  for (size_t i = 0; i < s.points.size(); ++i) {
    const auto& p = s.points[i];
    if (!p.allFinite()) {
      broken = true;
      continue;
    }
    if (i % stride != 0 && !broken) continue;
    if (broken && in_line) {
      o << "\"/>\n";
      in_line = false;
    }
    broken = false;
    if (!in_line) {
      o << open;
      in_line = true;
    }
    o << F(f.px(p.x())) << "," << F(f.py(p.y())) << " ";
  }
  // A series with no finite point still writes one (empty) polyline, as before.
  if (!in_line) o << open;
  o << "\"/>\n";
}

// The data range of the series' finite points plus a 4% margin; equal_axes: the same metres per
// pixel on both axes.
Frame FitFrame(const std::vector<SvgSeries>& series, bool equal_axes) {
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const auto& s : series)
    for (const auto& p : s.points) {
      if (!p.allFinite()) continue;
      x0 = std::min(x0, p.x());
      x1 = std::max(x1, p.x());
      y0 = std::min(y0, p.y());
      y1 = std::max(y1, p.y());
    }
  if (!(x1 >= x0)) x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  if (x1 - x0 < 1e-9) x0 -= 0.5, x1 += 0.5;
  if (y1 - y0 < 1e-9) y0 -= 0.5, y1 += 0.5;
  const double mx = 0.04 * (x1 - x0), my = 0.04 * (y1 - y0);
  Frame f{x0 - mx, x1 + mx, y0 - my, y1 + my};
  if (equal_axes) {
    // Same metres per pixel on both axes.
    const double w = kWidth - kLeft - kRight, h = kHeight - kTop - kBottom;
    const double sx = (f.x1 - f.x0) / w, sy = (f.y1 - f.y0) / h, s = std::max(sx, sy);
    const double cx = 0.5 * (f.x0 + f.x1), cy = 0.5 * (f.y0 + f.y1);
    f = Frame{cx - 0.5 * s * w, cx + 0.5 * s * w, cy - 0.5 * s * h, cy + 0.5 * s * h};
  }
  return f;
}

// Blue (low) -> yellow -> red (high), five stops, t in [0, 1].
std::string ErrorColor(double t) {
  static const double kStops[5][3] = {{44, 123, 182}, {171, 217, 233}, {255, 255, 191}, {253, 174, 97}, {215, 25, 28}};
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * 4;
  const int i = std::min(3, static_cast<int>(t));
  const double u = t - i;
  char buf[8];
  int c[3];
  for (int k = 0; k < 3; ++k) c[k] = static_cast<int>(std::lround(kStops[i][k] + u * (kStops[i + 1][k] - kStops[i][k])));
  std::snprintf(buf, sizeof(buf), "#%02x%02x%02x", c[0], c[1], c[2]);
  return buf;
}

}  // namespace

std::string SvgLineChart(const std::string& title, const std::string& x_label, const std::string& y_label,
                         const std::vector<SvgSeries>& series, bool equal_axes) {
  const Frame f = FitFrame(series, equal_axes);
  std::vector<std::string> labels;
  for (const auto& s : series) labels.push_back(s.label);
  std::ostringstream o;
  Header(o, title, ChartWidth(labels));
  Axes(o, f, x_label, y_label);
  for (size_t k = 0; k < series.size(); ++k) {
    const auto& s = series[k];
    const std::string color = s.color.empty() ? kPalette[k % 10] : s.color;
    Polylines(o, f, s, color);
    LegendEntry(o, k, s.label, color, s.dashed, s.dotted);
  }
  o << "</svg>\n";
  return o.str();
}

std::string SvgPaletteColor(size_t k) { return kPalette[k % 10]; }

std::string SvgErrorColoredPath(const std::string& title, const std::string& x_label, const std::string& y_label,
                                const SvgSeries& reference, const SvgSeries& path, const std::vector<double>& values,
                                const std::string& value_label) {
  const Frame f = FitFrame({reference, path}, true);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (double v : values)
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  if (!(hi >= lo)) lo = 0, hi = 1;
  const double span = hi - lo > 0 ? hi - lo : 1;
  std::ostringstream o;
  Header(o, title, ChartWidth({reference.label, path.label + ": " + value_label}));
  Axes(o, f, x_label, y_label);
  Polylines(o, f, reference, reference.color.empty() ? "#7f7f7f" : reference.color);
  LegendEntry(o, 0, reference.label, reference.color.empty() ? "#7f7f7f" : reference.color, reference.dashed);
  // One segment per consecutive pair of finite points, coloured by the mean of its two values.
  const size_t n = std::min(path.points.size(), values.size());
  const size_t stride = std::max<size_t>(1, n / 4000);
  for (size_t i = 0; i + 1 < n; i += stride) {
    const size_t j = std::min(n - 1, i + stride);
    const auto& a = path.points[i];
    const auto& b = path.points[j];
    if (!a.allFinite() || !b.allFinite()) continue;
    o << "<line x1=\"" << F(f.px(a.x())) << "\" y1=\"" << F(f.py(a.y())) << "\" x2=\"" << F(f.px(b.x())) << "\" y2=\""
      << F(f.py(b.y())) << "\" stroke=\"" << ErrorColor((0.5 * (values[i] + values[j]) - lo) / span)
      << "\" stroke-width=\"2\"/>\n";
  }
  // Colour bar in the legend column: high at the top.
  const double x = kPlotRight + 12, y0 = kTop + 40, h = 200;
  o << "<text x=\"" << x << "\" y=\"" << y0 - 8 << "\">" << Escape(path.label + ": " + value_label) << "</text>\n";
  for (int k = 0; k < 20; ++k)
    o << "<rect x=\"" << x << "\" y=\"" << F(y0 + h * k / 20.0) << "\" width=\"16\" height=\"" << F(h / 20.0 + 0.5)
      << "\" fill=\"" << ErrorColor(1.0 - (k + 0.5) / 20.0) << "\"/>\n";
  o << "<text x=\"" << x + 22 << "\" y=\"" << y0 + 8 << "\">" << F(hi) << "</text>\n<text x=\"" << x + 22
    << "\" y=\"" << y0 + h << "\">" << F(lo) << "</text>\n</svg>\n";
  return o.str();
}

std::string SvgStack(const std::vector<std::string>& charts) {
  double width = kWidth;
  std::vector<std::string> bodies;
  for (const auto& c : charts) {
    // Each chart without its XML declaration, nested as an <svg> at its offset.
    const size_t start = c.find("<svg");
    bodies.push_back(start == std::string::npos ? c : c.substr(start));
    const size_t w = c.find("width=\"", start == std::string::npos ? 0 : start);
    double v = 0;
    if (w != std::string::npos && std::from_chars(c.data() + w + 7, c.data() + c.size(), v).ec == std::errc())
      width = std::max(width, v);
  }
  const double height = kHeight * static_cast<double>(std::max<size_t>(1, charts.size()));
  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height << "\" viewBox=\"0 0 "
    << width << " " << height << "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  for (size_t k = 0; k < bodies.size(); ++k) {
    std::string b = bodies[k];
    b.replace(0, 4, "<svg x=\"0\" y=\"" + F(kHeight * static_cast<double>(k)) + "\"");
    o << b;
  }
  o << "</svg>\n";
  return o.str();
}

std::string SvgBoxplotChart(const std::string& title, const std::string& y_label, const std::vector<SvgBox>& boxes,
                            const std::string& x_label) {
  std::vector<std::string> groups, labels;
  for (const auto& b : boxes) {
    if (std::find(groups.begin(), groups.end(), b.group) == groups.end()) groups.push_back(b.group);
    if (std::find(labels.begin(), labels.end(), b.label) == labels.end()) labels.push_back(b.label);
  }
  double y0 = std::numeric_limits<double>::infinity(), y1 = -y0;
  for (const auto& b : boxes) {
    if (b.stats.count == 0) continue;
    y0 = std::min(y0, b.stats.whisker_low);
    y1 = std::max(y1, b.stats.whisker_high);
  }
  if (!(y1 >= y0)) y0 = 0, y1 = 1;
  y0 = std::min(y0, 0.0);
  if (y1 - y0 < 1e-12) y1 = y0 + 1;
  y1 += 0.05 * (y1 - y0);
  const double ng = std::max<size_t>(1, groups.size());
  Frame f{0, ng, y0, y1};
  // A series' colour: its box's own, else the palette by series index.
  std::map<std::string, std::string> colors;
  for (size_t l = 0; l < labels.size(); ++l) colors[labels[l]] = kPalette[l % 10];
  for (const auto& b : boxes)
    if (!b.color.empty()) colors[b.label] = b.color;
  std::ostringstream o;
  Header(o, title, ChartWidth(labels));
  Axes(o, f, x_label, y_label, false);
  const double gw = (kWidth - kLeft - kRight) / ng;
  const double nl = std::max<size_t>(1, labels.size());
  const double bw = gw * 0.8 / nl;
  for (size_t g = 0; g < groups.size(); ++g) {
    o << "<text x=\"" << F(kLeft + gw * (static_cast<double>(g) + 0.5)) << "\" y=\"" << kHeight - kBottom + 16
      << "\" text-anchor=\"middle\">" << Escape(groups[g]) << "</text>\n";
  }
  for (const auto& b : boxes) {
    if (b.stats.count == 0) continue;
    const size_t g = static_cast<size_t>(std::find(groups.begin(), groups.end(), b.group) - groups.begin());
    const size_t l = static_cast<size_t>(std::find(labels.begin(), labels.end(), b.label) - labels.begin());
    const std::string& color = colors[b.label];
    const double x = kLeft + gw * static_cast<double>(g) + gw * 0.1 + bw * static_cast<double>(l);
    const double xc = x + bw / 2;
    const auto& s = b.stats;
    o << "<line x1=\"" << F(xc) << "\" y1=\"" << F(f.py(s.whisker_low)) << "\" x2=\"" << F(xc) << "\" y2=\""
      << F(f.py(s.whisker_high)) << "\" stroke=\"" << color << "\"/>\n";
    o << "<rect x=\"" << F(x + bw * 0.1) << "\" y=\"" << F(f.py(s.q3)) << "\" width=\"" << F(bw * 0.8) << "\" height=\""
      << F(std::max(0.5, f.py(s.q1) - f.py(s.q3))) << "\" fill=\"" << color << "\" fill-opacity=\"0.3\" stroke=\""
      << color << "\"/>\n";
    o << "<line x1=\"" << F(x + bw * 0.1) << "\" y1=\"" << F(f.py(s.median)) << "\" x2=\"" << F(x + bw * 0.9)
      << "\" y2=\"" << F(f.py(s.median)) << "\" stroke=\"black\" stroke-width=\"2\"/>\n";
  }
  for (size_t l = 0; l < labels.size(); ++l) LegendEntry(o, l, labels[l], colors[labels[l]], false);
  o << "</svg>\n";
  return o.str();
}

std::string SvgBarChart(const std::string& title, const std::string& y_label, const std::vector<SvgBar>& bars,
                        const std::string& x_label) {
  std::vector<std::string> groups, labels;
  std::map<std::string, std::string> colors;
  double y1 = 0;
  for (const auto& b : bars) {
    if (std::find(groups.begin(), groups.end(), b.group) == groups.end()) groups.push_back(b.group);
    if (std::find(labels.begin(), labels.end(), b.label) == labels.end()) {
      labels.push_back(b.label);
      colors[b.label] = b.color.empty() ? kPalette[(labels.size() - 1) % 10] : b.color;
    }
    if (std::isfinite(b.value)) y1 = std::max(y1, b.value);
  }
  if (!(y1 > 0)) y1 = 1;
  const double ng = std::max<size_t>(1, groups.size());
  Frame f{0, ng, 0, y1 * 1.05};
  std::ostringstream o;
  Header(o, title, ChartWidth(labels));
  Axes(o, f, x_label, y_label, false);
  const double gw = (kWidth - kLeft - kRight) / ng;
  const double bw = gw * 0.8 / static_cast<double>(std::max<size_t>(1, labels.size()));
  for (size_t g = 0; g < groups.size(); ++g) {
    o << "<text x=\"" << F(kLeft + gw * (static_cast<double>(g) + 0.5)) << "\" y=\"" << kHeight - kBottom + 16
      << "\" text-anchor=\"middle\">" << Escape(groups[g]) << "</text>\n";
  }
  for (const auto& b : bars) {
    if (!std::isfinite(b.value)) continue;
    const size_t g = static_cast<size_t>(std::find(groups.begin(), groups.end(), b.group) - groups.begin());
    const size_t l = static_cast<size_t>(std::find(labels.begin(), labels.end(), b.label) - labels.begin());
    const double x = kLeft + gw * static_cast<double>(g) + gw * 0.1 + bw * static_cast<double>(l);
    o << "<rect x=\"" << F(x + bw * 0.1) << "\" y=\"" << F(f.py(b.value)) << "\" width=\"" << F(bw * 0.8)
      << "\" height=\"" << F(std::max(0.5, f.py(0) - f.py(b.value))) << "\" fill=\"" << colors[b.label]
      << "\" stroke=\"" << colors[b.label] << "\"/>\n";
  }
  for (size_t l = 0; l < labels.size(); ++l) LegendEntry(o, l, labels[l], colors[labels[l]], false);
  o << "</svg>\n";
  return o.str();
}

}  // namespace semslam::eval
