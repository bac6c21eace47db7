// app/plot.hpp — line plots of CSV columns as SVG, drawn by gnuplot (Debian's gnuplot-nox).
#pragma once

#include <string>
#include <vector>

namespace flexframe {

struct PlotSeries {
  std::string column;  ///< CSV header name, e.g. "beam.u_b[2]"
  std::string title;   ///< legend
};

struct Figure {
  std::string csv, svg, title, ylabel;
  std::vector<PlotSeries> series;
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
