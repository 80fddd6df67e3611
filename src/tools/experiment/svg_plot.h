// An experiment's figure as a standalone SVG document: the plots of `raylab experiment` (e.g. the log-log
// RMSE-against-time curves of thesis Figure 4.10) without a plotting library. Linear or logarithmic axes
// (decade ticks with minor ticks at 2..9), a grid, one colour and marker per series, the spread
// (yLow..yHigh) as a translucent band (or error bars for single points), a legend.
#pragma once

#include <string>

namespace rl {

struct ExperimentFigure;

// Points that cannot be drawn (not finite, or not positive on a log axis) are left out and break the line.
std::string svgPlot(const ExperimentFigure& f, int width = 640, int height = 420);

}  // namespace rl
