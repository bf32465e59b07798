#pragma once
/// @file
/// A small, dependency-free SVG plot writer for the figures grainpack produces itself (the size
/// histogram of spec Fig. 3, accuracy-vs-cost plots, the study report). One plot = one pair of
/// axes with any number of series; the output is a standalone SVG 1.1 file that browsers,
/// Inkscape and LaTeX (via svg/inkscape) open directly.
///
/// Usage:
/// @code
///   grainpack::SvgPlot plot("Particle size distribution");
///   plot.x_axis("r (m)").y_axis("probability density (1/m)");
///   plot.histogram("sample, N = 10000", edges, density);      // edges.size() == density.size() + 1
///   plot.line("Eq. 8, truncated", r, pdf);
///   plot.write("sizes.svg");                                  // atomic (temp file + rename)
/// @endcode
/// Log axes: `plot.y_axis("error", grainpack::AxisScale::log)`; non-positive values on a log axis
/// are skipped (a line is broken there). Axis ranges default to the data range padded to "nice"
/// tick values; set them with `x_range` / `y_range`. Colours cycle through a colour-blind-safe
/// palette (Okabe-Ito) unless a series gives its own.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace grainpack {

enum class AxisScale : unsigned char { linear, log };

/// How one series is drawn.
struct SeriesStyle {
  std::string color;          ///< any SVG colour ("#0072B2", "black"); empty = next palette colour
  double line_width = 1.8;    ///< px
  bool dashed = false;
  double marker_radius = 3.0; ///< px, for scatter / markers
  bool markers = false;       ///< line: also draw a marker at each point
  double opacity = 1.0;       ///< fill opacity for histogram bars (0..1)
};

class SvgPlot {
 public:
  /// `width` x `height` pixels for the whole figure (axes, labels, legend included).
  explicit SvgPlot(std::string title = {}, double width = 720, double height = 450);

  SvgPlot& x_axis(std::string label, AxisScale scale = AxisScale::linear);
  SvgPlot& y_axis(std::string label, AxisScale scale = AxisScale::linear);
  /// Fixed axis ranges (data units). Without them the range is the data range, expanded to ticks.
  SvgPlot& x_range(double lo, double hi);
  SvgPlot& y_range(double lo, double hi);

  /// Polyline through (x[i], y[i]) in the given order. Sizes must match (std::invalid_argument).
  SvgPlot& line(std::string name, std::vector<double> x, std::vector<double> y, SeriesStyle style = {});
  /// Markers only.
  SvgPlot& scatter(std::string name, std::vector<double> x, std::vector<double> y, SeriesStyle style = {});
  /// Bars: bar i spans [edges[i], edges[i+1]] with height heights[i] (edges.size() == heights.size() + 1).
  SvgPlot& histogram(std::string name, std::vector<double> edges, std::vector<double> heights,
                     SeriesStyle style = {});
  /// Horizontal / vertical reference lines across the whole plot (e.g. a tolerance), dashed grey
  /// unless styled; `name` goes into the legend when non-empty.
  SvgPlot& hline(double y, std::string name = {}, SeriesStyle style = {});
  SvgPlot& vline(double x, std::string name = {}, SeriesStyle style = {});
  /// A free text line under the title (e.g. the command that made the figure, the machine).
  SvgPlot& subtitle(std::string text);
  /// Legend corner: "top-right" (default), "top-left", "bottom-right", "bottom-left", or "none".
  SvgPlot& legend(std::string position);

  /// The SVG document.
  [[nodiscard]] std::string render() const;
  /// render() written atomically to `file` (std::runtime_error on failure).
  void write(const std::filesystem::path& file) const;

  /// "Nice" tick positions covering [lo, hi] (about `target` ticks, steps 1, 2, 5 x 10^k) for a
  /// linear axis, decades (and 2, 5 between them when fewer than three decades) for a log axis.
  /// Exposed for tests.
  static std::vector<double> ticks(double lo, double hi, AxisScale scale, int target = 6);

 private:
  enum class Kind : unsigned char { line, scatter, histogram, hline, vline };
  struct Series {
    Kind kind;
    std::string name;
    std::vector<double> x, y;
    SeriesStyle style;
  };
  struct Axis {
    std::string label;
    AxisScale scale = AxisScale::linear;
    std::optional<double> lo, hi;
  };
  SvgPlot& add(Kind kind, std::string name, std::vector<double> x, std::vector<double> y, SeriesStyle style);

  std::string title_, subtitle_, legend_ = "top-right";
  double width_, height_;
  Axis x_, y_;
  std::vector<Series> series_;
};

}  // namespace grainpack
