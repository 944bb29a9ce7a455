#pragma once
/// Line plots drawn with OpenCV (no plotting dependency): axes, ticks at
/// "nice" numbers, grid, axis labels, title and a legend. Used by
/// `lctrack eval --plots` for the paper's figures 6, 7 and 10.
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace lct::plot {

struct Series {
  std::string label;
  std::vector<double> x;
  std::vector<double> y;  ///< same size as x; a non-finite value breaks the line
  cv::Scalar color_bgr{0, 0, 0};
  int thickness_px = 2;
  bool dashed = false;
};

struct Figure {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<Series> series;
  int width_px = 960;
  int height_px = 480;
};

/// The i-th colour of a qualitative palette (Tableau 10), BGR.
cv::Scalar palette(int i);

/// Tick positions at multiples of 1, 2 or 5 × 10^k covering [lo, hi] with
/// about `target_count` intervals. lo < hi is required (std::invalid_argument).
std::vector<double> nice_ticks(double lo, double hi, int target_count);

/// A tick label with as many decimals as the tick step needs ("0.25", "100").
std::string format_tick(double value, double step);

/// Renders the figure as an 8-bit BGR image. Series without finite points are
/// listed in the legend but draw nothing; an all-empty figure still draws axes
/// over [0, 1].
cv::Mat render(const Figure& figure);

/// Renders and writes a PNG atomically (temporary name, then rename).
/// Throws std::runtime_error when the file cannot be written.
void write_png(const Figure& figure, const std::string& path);

}  // namespace lct::plot
