#pragma once
/// Summary statistics and error measures used by eval's report.json.
#include <vector>

#include "core/types.hpp"

namespace lct::eval {

struct Stats {
  int count = 0;
  double mean = 0.0;
  double rms = 0.0;
  double min = 0.0;  ///< smallest value
  double max = 0.0;  ///< largest value (not absolute)
  double median = 0.0;
  double p95 = 0.0;  ///< 95th percentile (linear interpolation between order statistics)
};

/// Statistics of a sample; all zero with count 0 for an empty sample.
/// Non-finite values are not allowed (std::invalid_argument).
Stats compute_stats(const std::vector<double>& values);

/// Rotation angle of R_a^T R_b, radians in [0, π].
double rotation_angle_between(const Mat3& R_a, const Mat3& R_b);

}  // namespace lct::eval
