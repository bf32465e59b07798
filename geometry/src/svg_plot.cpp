// SVG plot writer, see svg_plot.hpp. Plain string building; no state beyond the SvgPlot value.
#include "grainpack/geometry/svg_plot.hpp"

#include "grainpack/geometry/packing_io.hpp"  // write_file_atomically

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace grainpack {
namespace {

// Okabe & Ito (2008) colour-blind-safe palette, black last.
constexpr const char* palette[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442",
                                   "#000000"};
constexpr int palette_size = 8;

std::string esc(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

// Pixel coordinates with two decimals: sub-pixel precision, compact files.
std::string px(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

// Tick labels: plain %g for moderate magnitudes, 10^k for exact decades on log axes.
std::string tick_label(double v, AxisScale scale) {
  if (scale == AxisScale::log) {
    const double k = std::round(std::log10(v));
    if (std::abs(v - std::pow(10.0, k)) <= 1e-9 * v && (k < -2 || k > 3))
      return "10<tspan dy=\"-0.5em\" font-size=\"75%\">" + std::to_string(static_cast<int>(k)) + "</tspan>";
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", std::abs(v) < 1e-300 ? 0.0 : v);
  return buf;
}

double nice_step(double raw) {
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * mag >= raw * (1 - 1e-12)) return m * mag;
  return 10.0 * mag;
}

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v, AxisScale s) {
    if (!std::isfinite(v) || (s == AxisScale::log && !(v > 0.0))) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  [[nodiscard]] bool empty() const { return !(lo <= hi); }
};

// Final axis range: explicit if given; else the data range, widened to a non-empty interval
// and snapped outward to tick positions.
Range finish_range(Range r, std::optional<double> lo, std::optional<double> hi, AxisScale scale,
                   double headroom = 0.0) {
  if (r.empty()) r = scale == AxisScale::log ? Range{1.0, 10.0} : Range{0.0, 1.0};
  if (lo) r.lo = *lo;
  if (hi) r.hi = *hi;
  if (scale == AxisScale::log) {
    if (!(r.lo > 0.0)) r.lo = r.hi > 0.0 ? r.hi / 10.0 : 1.0;
    if (!(r.hi > r.lo)) r.hi = r.lo * 10.0;
    if (!lo) r.lo = std::pow(10.0, std::floor(std::log10(r.lo) + 1e-12));
    if (!hi && headroom > 0.0) r.hi = r.lo * std::pow(r.hi / r.lo, 1.0 / (1.0 - headroom));
    if (!hi) r.hi = std::pow(10.0, std::ceil(std::log10(r.hi) - 1e-12));
    if (!(r.hi > r.lo)) r.hi = r.lo * 10.0;
    return r;
  }
  if (!(r.hi > r.lo)) {
    const double pad = r.lo == 0.0 ? 1.0 : 0.1 * std::abs(r.lo);
    r.lo -= pad;
    r.hi += pad;
  }
  // Headroom above the data (a fraction of the final range), e.g. for a legend at the top.
  if (!hi && headroom > 0.0) r.hi = r.lo + (r.hi - r.lo) / (1.0 - headroom);
  const double step = nice_step((r.hi - r.lo) / 6.0);
  if (!lo) r.lo = std::floor(r.lo / step + 1e-9) * step;
  if (!hi) r.hi = std::ceil(r.hi / step - 1e-9) * step;
  return r;
}

}  // namespace

SvgPlot::SvgPlot(std::string title, double width, double height)
    : title_(std::move(title)), width_(width), height_(height) {
  if (!(width >= 200 && height >= 150)) throw std::invalid_argument("SvgPlot: width and height must be >= 200 x 150 px");
}

SvgPlot& SvgPlot::x_axis(std::string label, AxisScale scale) {
  x_.label = std::move(label);
  x_.scale = scale;
  return *this;
}
SvgPlot& SvgPlot::y_axis(std::string label, AxisScale scale) {
  y_.label = std::move(label);
  y_.scale = scale;
  return *this;
}
SvgPlot& SvgPlot::x_range(double lo, double hi) {
  if (!(hi > lo)) throw std::invalid_argument("SvgPlot::x_range: need hi > lo");
  x_.lo = lo;
  x_.hi = hi;
  return *this;
}
SvgPlot& SvgPlot::y_range(double lo, double hi) {
  if (!(hi > lo)) throw std::invalid_argument("SvgPlot::y_range: need hi > lo");
  y_.lo = lo;
  y_.hi = hi;
  return *this;
}
SvgPlot& SvgPlot::subtitle(std::string text) {
  subtitle_ = std::move(text);
  return *this;
}
SvgPlot& SvgPlot::legend(std::string position) {
  if (position != "top-right" && position != "top-left" && position != "bottom-right" && position != "bottom-left" &&
      position != "none")
    throw std::invalid_argument("SvgPlot::legend: expected top-right, top-left, bottom-right, bottom-left or none, got '" +
                                position + "'");
  legend_ = std::move(position);
  return *this;
}

SvgPlot& SvgPlot::add(Kind kind, std::string name, std::vector<double> x, std::vector<double> y, SeriesStyle style) {
  if (style.color.empty()) {
    int used = 0;
    for (const auto& s : series_)
      if (s.kind != Kind::hline && s.kind != Kind::vline) ++used;
    style.color = (kind == Kind::hline || kind == Kind::vline) ? "#555555" : palette[used % palette_size];
  }
  series_.push_back({kind, std::move(name), std::move(x), std::move(y), std::move(style)});
  return *this;
}

SvgPlot& SvgPlot::line(std::string name, std::vector<double> x, std::vector<double> y, SeriesStyle style) {
  if (x.size() != y.size()) throw std::invalid_argument("SvgPlot::line '" + name + "': x and y differ in length");
  return add(Kind::line, std::move(name), std::move(x), std::move(y), std::move(style));
}
SvgPlot& SvgPlot::scatter(std::string name, std::vector<double> x, std::vector<double> y, SeriesStyle style) {
  if (x.size() != y.size()) throw std::invalid_argument("SvgPlot::scatter '" + name + "': x and y differ in length");
  return add(Kind::scatter, std::move(name), std::move(x), std::move(y), std::move(style));
}
SvgPlot& SvgPlot::histogram(std::string name, std::vector<double> edges, std::vector<double> heights,
                            SeriesStyle style) {
  if (edges.size() != heights.size() + 1)
    throw std::invalid_argument("SvgPlot::histogram '" + name + "': need edges.size() == heights.size() + 1");
  if (style.opacity == 1.0) style.opacity = 0.55;  // bars under lines stay readable
  return add(Kind::histogram, std::move(name), std::move(edges), std::move(heights), std::move(style));
}
SvgPlot& SvgPlot::hline(double y, std::string name, SeriesStyle style) {
  if (style.color.empty()) style.dashed = true;
  return add(Kind::hline, std::move(name), {}, {y}, std::move(style));
}
SvgPlot& SvgPlot::vline(double x, std::string name, SeriesStyle style) {
  if (style.color.empty()) style.dashed = true;
  return add(Kind::vline, std::move(name), {x}, {}, std::move(style));
}

std::vector<double> SvgPlot::ticks(double lo, double hi, AxisScale scale, int target) {
  std::vector<double> t;
  if (!(hi > lo)) return t;
  if (scale == AxisScale::log) {
    if (!(lo > 0.0)) return t;
    const int k0 = static_cast<int>(std::ceil(std::log10(lo) - 1e-9));
    const int k1 = static_cast<int>(std::floor(std::log10(hi) + 1e-9));
    const int decades = k1 - k0 + 1;
    const int every = std::max(1, (decades + target - 1) / target);
    for (int k = k0; k <= k1; ++k)
      if ((k - k0) % every == 0) t.push_back(std::pow(10.0, k));
    if (decades < 3) {
      // Too few decades to read values off: add 2 and 5 between them.
      for (int k = k0 - 1; k <= k1; ++k)
        for (double m : {2.0, 5.0}) {
          const double v = m * std::pow(10.0, k);
          if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) t.push_back(v);
        }
      std::sort(t.begin(), t.end());
    }
    return t;
  }
  const double step = nice_step((hi - lo) / std::max(1, target));
  const double first = std::ceil(lo / step - 1e-9);
  for (double k = first;; k += 1.0) {
    double v = k * step;
    if (v > hi + 1e-9 * step) break;
    if (std::abs(v) < 1e-12 * step) v = 0.0;
    t.push_back(v);
    if (t.size() > 1000) break;
  }
  return t;
}

std::string SvgPlot::render() const {
  // --- ranges ---
  Range xr, yr;
  bool has_bars = false;
  for (const auto& s : series_) {
    switch (s.kind) {
      case Kind::line:
      case Kind::scatter:
        for (double v : s.x) xr.add(v, x_.scale);
        for (double v : s.y) yr.add(v, y_.scale);
        break;
      case Kind::histogram:
        has_bars = true;
        for (double v : s.x) xr.add(v, x_.scale);
        for (double v : s.y) yr.add(v, y_.scale);
        break;
      case Kind::hline: yr.add(s.y[0], y_.scale); break;
      case Kind::vline: xr.add(s.x[0], x_.scale); break;
    }
  }
  if (has_bars && y_.scale == AxisScale::linear) yr.add(0.0, AxisScale::linear);  // bars stand on 0
  // --- layout (px) ---
  const double top = 18.0 + (title_.empty() ? 0.0 : 24.0) + (subtitle_.empty() ? 0.0 : 18.0);
  const double left = y_.label.empty() ? 62.0 : 82.0;
  const double right = 24.0;
  const double bottom = x_.label.empty() ? 40.0 : 60.0;
  const double pw = width_ - left - right, ph = height_ - top - bottom;
  std::size_t legend_rows = 0;
  for (const auto& s : series_)
    if (!s.name.empty()) ++legend_rows;
  const double legend_row = 19.0;
  const double legend_h = 10.0 + legend_row * static_cast<double>(legend_rows);
  // A top legend gets its own band above the data, so it never hides a curve's maximum.
  const bool legend_on_top = legend_rows > 0 && legend_.rfind("top", 0) == 0;
  const double headroom = legend_on_top ? std::min(0.5, (legend_h + 14.0) / ph) : 0.0;

  const Range X = finish_range(xr, x_.lo, x_.hi, x_.scale);
  const Range Y = finish_range(yr, y_.lo, y_.hi, y_.scale, headroom);
  auto tx = [&](double v) { return x_.scale == AxisScale::log ? std::log10(v) : v; };
  auto ty = [&](double v) { return y_.scale == AxisScale::log ? std::log10(v) : v; };
  const double tx0 = tx(X.lo), tx1 = tx(X.hi), ty0 = ty(Y.lo), ty1 = ty(Y.hi);
  auto mx = [&](double v) { return left + (tx(v) - tx0) / (tx1 - tx0) * pw; };
  auto my = [&](double v) { return top + ph - (ty(v) - ty0) / (ty1 - ty0) * ph; };
  auto valid_x = [&](double v) { return std::isfinite(v) && (x_.scale == AxisScale::linear || v > 0.0); };
  auto valid_y = [&](double v) { return std::isfinite(v) && (y_.scale == AxisScale::linear || v > 0.0); };

  std::string o;
  o.reserve(16384);
  o += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  o += "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" + px(width_) + "\" height=\"" + px(height_) +
       "\" viewBox=\"0 0 " + px(width_) + " " + px(height_) +
       "\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\" font-size=\"13\">\n";
  o += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  o += "<defs><clipPath id=\"plot-area\"><rect x=\"" + px(left) + "\" y=\"" + px(top) + "\" width=\"" + px(pw) +
       "\" height=\"" + px(ph) + "\"/></clipPath></defs>\n";
  double ty_text = 26.0;
  if (!title_.empty()) {
    o += "<text x=\"" + px(width_ / 2) + "\" y=\"" + px(ty_text) + "\" text-anchor=\"middle\" font-size=\"16\" font-weight=\"bold\">" +
         esc(title_) + "</text>\n";
    ty_text += 18.0;
  }
  if (!subtitle_.empty())
    o += "<text x=\"" + px(width_ / 2) + "\" y=\"" + px(ty_text) + "\" text-anchor=\"middle\" font-size=\"11\" fill=\"#444\">" +
         esc(subtitle_) + "</text>\n";

  // --- grid, ticks, labels ---
  o += "<g stroke=\"#e3e3e3\" stroke-width=\"1\">\n";
  const std::vector<double> xt = ticks(X.lo, X.hi, x_.scale), yt = ticks(Y.lo, Y.hi, y_.scale);
  for (double v : xt) o += "<line x1=\"" + px(mx(v)) + "\" y1=\"" + px(top) + "\" x2=\"" + px(mx(v)) + "\" y2=\"" + px(top + ph) + "\"/>\n";
  for (double v : yt) o += "<line x1=\"" + px(left) + "\" y1=\"" + px(my(v)) + "\" x2=\"" + px(left + pw) + "\" y2=\"" + px(my(v)) + "\"/>\n";
  o += "</g>\n";
  o += "<rect x=\"" + px(left) + "\" y=\"" + px(top) + "\" width=\"" + px(pw) + "\" height=\"" + px(ph) +
       "\" fill=\"none\" stroke=\"#333\" stroke-width=\"1\"/>\n";
  o += "<g fill=\"#222\">\n";
  for (double v : xt) {
    o += "<line x1=\"" + px(mx(v)) + "\" y1=\"" + px(top + ph) + "\" x2=\"" + px(mx(v)) + "\" y2=\"" + px(top + ph + 5) +
         "\" stroke=\"#333\"/>\n";
    o += "<text x=\"" + px(mx(v)) + "\" y=\"" + px(top + ph + 19) + "\" text-anchor=\"middle\">" + tick_label(v, x_.scale) +
         "</text>\n";
  }
  for (double v : yt) {
    o += "<line x1=\"" + px(left - 5) + "\" y1=\"" + px(my(v)) + "\" x2=\"" + px(left) + "\" y2=\"" + px(my(v)) +
         "\" stroke=\"#333\"/>\n";
    o += "<text x=\"" + px(left - 8) + "\" y=\"" + px(my(v) + 4.5) + "\" text-anchor=\"end\">" + tick_label(v, y_.scale) +
         "</text>\n";
  }
  if (!x_.label.empty())
    o += "<text x=\"" + px(left + pw / 2) + "\" y=\"" + px(height_ - 14) + "\" text-anchor=\"middle\">" + esc(x_.label) +
         "</text>\n";
  if (!y_.label.empty())
    o += "<text transform=\"translate(" + px(18) + "," + px(top + ph / 2) + ") rotate(-90)\" text-anchor=\"middle\">" +
         esc(y_.label) + "</text>\n";
  o += "</g>\n";

  // --- series ---
  auto stroke_attrs = [](const SeriesStyle& st) {
    std::string a = " stroke=\"" + esc(st.color) + "\" stroke-width=\"" + px(st.line_width) + "\"";
    if (st.dashed) a += " stroke-dasharray=\"6,4\"";
    return a;
  };
  o += "<g clip-path=\"url(#plot-area)\">\n";
  // Bars first, so that lines and markers are drawn over them.
  for (const auto& s : series_) {
    if (s.kind != Kind::histogram) continue;
    const double base_y = y_.scale == AxisScale::log ? Y.lo : std::clamp(0.0, Y.lo, Y.hi);
    o += "<g fill=\"" + esc(s.style.color) + "\" fill-opacity=\"" + px(s.style.opacity) + "\" stroke=\"" + esc(s.style.color) +
         "\" stroke-width=\"0.6\">\n";
    for (std::size_t i = 0; i < s.y.size(); ++i) {
      if (!valid_x(s.x[i]) || !valid_x(s.x[i + 1]) || !valid_y(s.y[i])) continue;
      const double x0 = mx(s.x[i]), x1 = mx(s.x[i + 1]);
      const double y0 = my(s.y[i]), y1 = my(base_y);
      o += "<rect x=\"" + px(std::min(x0, x1)) + "\" y=\"" + px(std::min(y0, y1)) + "\" width=\"" + px(std::abs(x1 - x0)) +
           "\" height=\"" + px(std::abs(y1 - y0)) + "\"/>\n";
    }
    o += "</g>\n";
  }
  for (const auto& s : series_) {
    switch (s.kind) {
      case Kind::histogram: break;
      case Kind::line: {
        std::string d;
        bool pen_down = false;
        for (std::size_t i = 0; i < s.x.size(); ++i) {
          if (!valid_x(s.x[i]) || !valid_y(s.y[i])) {
            pen_down = false;  // break the line at points the axis cannot show
            continue;
          }
          d += (pen_down ? "L" : "M") + px(mx(s.x[i])) + "," + px(my(s.y[i]));
          pen_down = true;
        }
        if (!d.empty()) o += "<path fill=\"none\" stroke-linejoin=\"round\"" + stroke_attrs(s.style) + " d=\"" + d + "\"/>\n";
        if (!s.style.markers) break;
        [[fallthrough]];
      }
      case Kind::scatter:
        o += "<g fill=\"" + esc(s.style.color) + "\">\n";
        for (std::size_t i = 0; i < s.x.size(); ++i)
          if (valid_x(s.x[i]) && valid_y(s.y[i]))
            o += "<circle cx=\"" + px(mx(s.x[i])) + "\" cy=\"" + px(my(s.y[i])) + "\" r=\"" + px(s.style.marker_radius) + "\"/>\n";
        o += "</g>\n";
        break;
      case Kind::hline:
        if (valid_y(s.y[0]))
          o += "<line x1=\"" + px(left) + "\" y1=\"" + px(my(s.y[0])) + "\" x2=\"" + px(left + pw) + "\" y2=\"" + px(my(s.y[0])) +
               "\"" + stroke_attrs(s.style) + "/>\n";
        break;
      case Kind::vline:
        if (valid_x(s.x[0]))
          o += "<line x1=\"" + px(mx(s.x[0])) + "\" y1=\"" + px(top) + "\" x2=\"" + px(mx(s.x[0])) + "\" y2=\"" + px(top + ph) +
               "\"" + stroke_attrs(s.style) + "/>\n";
        break;
    }
  }
  o += "</g>\n";

  // --- legend ---
  std::vector<const Series*> named;
  for (const auto& s : series_)
    if (!s.name.empty()) named.push_back(&s);
  if (legend_ != "none" && !named.empty()) {
    std::size_t longest = 0;
    for (const auto* s : named) longest = std::max(longest, s->name.size());
    const double row = legend_row;
    const double lw = std::min(pw - 16.0, 44.0 + 7.0 * static_cast<double>(longest));
    const double lh = legend_h;
    const double lx = legend_.find("left") != std::string::npos ? left + 10.0 : left + pw - lw - 10.0;
    const double ly = legend_.find("bottom") != std::string::npos ? top + ph - lh - 10.0 : top + 10.0;
    o += "<g>\n<rect x=\"" + px(lx) + "\" y=\"" + px(ly) + "\" width=\"" + px(lw) + "\" height=\"" + px(lh) +
         "\" fill=\"white\" fill-opacity=\"0.88\" stroke=\"#999\" stroke-width=\"0.8\"/>\n";
    for (std::size_t i = 0; i < named.size(); ++i) {
      const Series& s = *named[i];
      const double cy = ly + 5.0 + row * (static_cast<double>(i) + 0.5);
      const double sx = lx + 8.0;
      if (s.kind == Kind::histogram) {
        o += "<rect x=\"" + px(sx) + "\" y=\"" + px(cy - 6) + "\" width=\"22\" height=\"12\" fill=\"" + esc(s.style.color) +
             "\" fill-opacity=\"" + px(s.style.opacity) + "\" stroke=\"" + esc(s.style.color) + "\" stroke-width=\"0.6\"/>\n";
      } else if (s.kind == Kind::scatter) {
        o += "<circle cx=\"" + px(sx + 11) + "\" cy=\"" + px(cy) + "\" r=\"" + px(s.style.marker_radius) + "\" fill=\"" +
             esc(s.style.color) + "\"/>\n";
      } else {
        o += "<line x1=\"" + px(sx) + "\" y1=\"" + px(cy) + "\" x2=\"" + px(sx + 22) + "\" y2=\"" + px(cy) + "\"" +
             stroke_attrs(s.style) + "/>\n";
        if (s.style.markers)
          o += "<circle cx=\"" + px(sx + 11) + "\" cy=\"" + px(cy) + "\" r=\"" + px(s.style.marker_radius) + "\" fill=\"" +
               esc(s.style.color) + "\"/>\n";
      }
      o += "<text x=\"" + px(sx + 30) + "\" y=\"" + px(cy + 4.5) + "\">" + esc(s.name) + "</text>\n";
    }
    o += "</g>\n";
  }
  o += "</svg>\n";
  return o;
}

void SvgPlot::write(const std::filesystem::path& file) const { write_file_atomically(file, render()); }

}  // namespace grainpack
