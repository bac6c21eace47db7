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

}  // namespace flexframe
