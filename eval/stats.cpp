#include "eval/stats.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "core/se3.hpp"

namespace lct::eval {

Stats compute_stats(const std::vector<double>& values) {
  Stats s;
  if (values.empty()) return s;
  for (double v : values) {
    if (!std::isfinite(v)) throw std::invalid_argument("compute_stats: non-finite value");
  }
  s.count = static_cast<int>(values.size());
  double sum = 0.0, sum_sq = 0.0;
  for (double v : values) {
    sum += v;
    sum_sq += v * v;
  }
  s.mean = sum / s.count;
  s.rms = std::sqrt(sum_sq / s.count);
  std::vector<double> sorted = values;
  std::sort(sorted.begin(), sorted.end());
  s.min = sorted.front();
  s.max = sorted.back();
  auto quantile = [&](double q) {
    const double pos = q * (s.count - 1);
    const auto lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
    return sorted[lo] + (pos - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
  };
  s.median = quantile(0.5);
  s.p95 = quantile(0.95);
  return s;
}

double rotation_angle_between(const Mat3& R_a, const Mat3& R_b) {
  return log_so3(R_a.transpose() * R_b).norm();  // accurate near 0 and π
}

}  // namespace lct::eval
