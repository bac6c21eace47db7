// app/plot.hpp — line plots of results and log-log charts as SVG or PNG, drawn by gnuplot
// (Debian's gnuplot-nox).
#pragma once

#include <string>
#include <vector>

namespace flexframe {

/// One curve of a line plot.
struct PlotCurve {
  std::string title;
  std::vector<double> x, y;
  /// A curve of a second result drawn over the first's (`--vs`): dashed and thinner, so that
  /// where the two coincide both stay visible.
  bool overlay = false;
};

/// Reference points (e.g. a published table's values), drawn as open symbols over the curves.
struct PlotMarks {
  std::string title;
  std::vector<double> x, y;
  int point = 6;  ///< gnuplot point type (6: open circle, 8: open triangle)
};

/// Curves against time with reference points; `out` ending in .svg or .png.
struct LinePlot {
  std::string out, title, xlabel = "time [s]", ylabel;
  std::vector<PlotCurve> curves;
  std::vector<PlotMarks> marks;
};

/// Tick marks of one axis in one format: every label of the axis has the same number of
/// decimals, and a range too small or too large for plain decimals is shown scaled by 10^exponent
/// (a multiple of 3), which the axis label states.
struct AxisTicks {
  double step = 1.0;  ///< between ticks, unscaled
  int exponent = 0;   ///< values are shown divided by 10^exponent
  int decimals = 0;   ///< of every label
  /// "×10⁻³" for exponent −3, "" for 0.
  std::string factor() const;
};

/// Ticks for data in [lo, hi]: about six steps of 1, 2 or 5 times a power of ten.
AxisTicks axis_ticks(double lo, double hi);

/// The gnuplot script that draws `p` (for tests; plot_lines runs it).
/// @throws ParameterError for an output that is neither .svg nor .png.
std::string line_plot_script(const LinePlot& p);

/// Writes p.out through gnuplot.
/// @return empty on success, else why not (gnuplot missing or failed, nothing to draw).
std::string plot_lines(const LinePlot& p);

/// A thesis figure: columns of one CSV result against time, with reference points.
struct PlotSeries {
  std::string column;  ///< CSV header name, e.g. "beam.u_b[2]"
  std::string title;   ///< legend
};

struct Figure {
  std::string csv, svg, title, ylabel;
  std::vector<PlotSeries> series;
  std::vector<PlotMarks> marks;
};

/// Writes fig.svg from fig.csv against its time column.
/// @return empty on success, else why not (gnuplot missing, column not found, gnuplot failed).
std::string plot(const Figure& fig);

/// One set of (x, y) points of a log-log chart; points with x or y <= 0 or not finite are left
/// out (a log axis cannot show them).
struct ScatterSeries {
  std::string title;
  std::vector<double> x, y;
  std::vector<std::string> labels;  ///< beside each point when not empty (e.g. "1e-06")
  bool lines = true;                ///< join the points (else points only)
  bool dashed = false;              ///< a thin dashed line without points (a fit)
  int color = 0;                    ///< gnuplot line colour index (0: the next in turn)
  int point = 7;                    ///< gnuplot point type (7: filled circle)
  int dash = 0;                     ///< gnuplot dash type of the joining line (0: solid)
};

/// A point that has no y (a failed or skipped run), drawn at the chart's top edge with a cross
/// and its label, so that it is seen rather than dropped.
struct EdgeMark {
  double x = 0.0;
  std::string label;
};

struct LogLogChart {
  std::string svg, title, xlabel, ylabel;
  std::vector<ScatterSeries> series;
  std::string marks_title = "failed";
  std::vector<EdgeMark> marks;
};

/// Writes chart.svg: every series on log-log axes, the marks at the top edge.
/// @return empty on success, else why not (gnuplot missing or failed, nothing to draw).
std::string plot_loglog(const LogLogChart& chart);

}  // namespace flexframe
