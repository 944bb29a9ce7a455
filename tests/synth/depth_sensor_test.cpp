#include "synth/depth_sensor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>

using namespace lct;
using lct::synth::depth_needs_normals;
using lct::synth::simulate_depth;

namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;

Mat3 camera_matrix(double f, double cx, double cy) {
  Mat3 K;
  K << f, 0, cx, 0, f, cy, 0, 0, 1;
  return K;
}

/// Depth on, the whole noise model off: Z quantised only.
DepthSpec exact_depth(double scale_mm = 0.1) {
  DepthSpec d;
  d.enabled = true;
  d.scale_mm = scale_mm;
  d.noise.enabled = false;
  return d;
}

/// Depth with the noise model on but every part of it off, for turning on one at a time.
DepthSpec quiet_noise() {
  DepthSpec d;
  d.enabled = true;
  d.noise.enabled = true;
  d.noise.sigma_mm = 0.0;
  d.noise.edge_px = 0;
  d.noise.grazing_deg = 90.0;
  d.noise.dropout = 0.0;
  return d;
}

int zeros(const cv::Mat& m) { return static_cast<int>(m.total()) - cv::countNonZero(m); }

/// K⁻¹ (u, v, 1): the camera-frame ray through a pixel centre, z = 1.
Vec3 ray(const Mat3& K, int x, int y) { return K.inverse() * Vec3(x, y, 1.0); }

/// Angle between a (camera-facing) normal and the ray back to the camera, degrees.
double grazing_angle_deg(const Vec3& normal, const Vec3& ray_cam) {
  return std::acos(std::clamp(-normal.normalized().dot(ray_cam.normalized()), -1.0, 1.0)) / kRadPerDeg;
}

}  // namespace

TEST_CASE("exact depth is Z rounded to the nearest step, and 0 where nothing is drawn, below one step or past 65535 steps", "[synth][depth]") {
  const Mat3 K = camera_matrix(100, 4, 0);
  // Neighbours far apart in Z: with the noise model off no edge is dropped either.
  const float z[] = {0.0f, 0.5f, 0.123456f, 6.5535f, 6.56f, -0.2f, std::numeric_limits<float>::quiet_NaN(), 0.00004f, 0.00006f};
  const cv::Mat z_m(1, 9, CV_32FC1, const_cast<float*>(z));
  const cv::Mat q = simulate_depth(z_m, cv::Mat(), K, exact_depth(0.1), 1);
  REQUIRE(q.type() == CV_16UC1);
  const int expected[] = {0, 5000, 1235, 65535, 0, 0, 0, 0, 1};
  for (int i = 0; i < 9; ++i) {
    INFO("pixel " << i << ", Z " << z[i] << " m");
    CHECK(q.at<std::uint16_t>(0, i) == expected[i]);
  }
  // A coarser step reaches farther: 6.56 m at 1 mm per unit.
  CHECK(simulate_depth(z_m, cv::Mat(), K, exact_depth(1.0), 1).at<std::uint16_t>(0, 4) == 6560);

  cv::Mat random_z(50, 50, CV_32FC1);
  cv::RNG(3).fill(random_z, cv::RNG::UNIFORM, 0.2, 6.0);
  for (double scale : {0.1, 0.25, 1.0}) {
    const cv::Mat r = simulate_depth(random_z, cv::Mat(), K, exact_depth(scale), 1);
    double worst = 0.0;
    for (int y = 0; y < r.rows; ++y)
      for (int x = 0; x < r.cols; ++x)
        worst = std::max(worst, std::abs(r.at<std::uint16_t>(y, x) * scale - 1e3 * random_z.at<float>(y, x)));
    CHECK(worst <= scale / 2 + 1e-9);
  }
  CHECK_THROWS_AS(simulate_depth(cv::Mat(3, 3, CV_64FC1, cv::Scalar(1.0)), cv::Mat(), K, exact_depth(), 1), std::invalid_argument);
  Mat3 skewed_row = K;
  skewed_row(1, 0) = 0.5;
  CHECK_THROWS_AS(simulate_depth(z_m, cv::Mat(), skewed_row, exact_depth(), 1), std::invalid_argument);
  CHECK_THROWS_AS(simulate_depth(z_m, cv::Mat(), K, exact_depth(0.0), 1), std::invalid_argument);
}

TEST_CASE("depth noise: the edge_px pixels on each side of a jump above edge_jump_mm are 0, a slope below it is kept", "[synth][depth]") {
  const Mat3 K = camera_matrix(100, 29.5, 19.5);
  cv::Mat step(40, 60, CV_32FC1, cv::Scalar(0.5f));
  step.colRange(30, 60).setTo(0.6f);  // 100 mm behind, from column 30 on
  DepthSpec d = quiet_noise();
  const auto zero_columns = [&](const cv::Mat& z) {
    const cv::Mat q = simulate_depth(z, cv::Mat(), K, d, 7);
    std::vector<int> cols;
    for (int x = 0; x < q.cols; ++x) {
      const int n = zeros(q.col(x));
      if (n == q.rows) cols.push_back(x);
      else CHECK(n == 0);  // whole columns or nothing
    }
    return cols;
  };
  CHECK(zero_columns(step).empty());  // edge_px 0: no band
  d.noise.edge_px = 1;
  CHECK(zero_columns(step) == std::vector<int>{29, 30});
  d.noise.edge_px = 3;
  CHECK(zero_columns(step) == std::vector<int>{27, 28, 29, 30, 31, 32});
  // Against nothing drawn: the band lies on the drawn side (the other side is 0 already).
  cv::Mat alone = step.clone();
  alone.colRange(0, 30).setTo(0.0f);
  d.noise.edge_px = 2;
  CHECK(zero_columns(alone) == std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23,
                                                   24, 25, 26, 27, 28, 29, 30, 31});
  // The jump threshold: 9.5 mm is a slope, 10.5 mm an edge.
  d.noise.edge_px = 1;
  for (const auto& [jump_m, is_edge] : {std::pair{0.0095f, false}, std::pair{0.0105f, true}}) {
    cv::Mat z(40, 60, CV_32FC1, cv::Scalar(0.5f));
    z.colRange(30, 60).setTo(0.5f + jump_m);
    CHECK(zero_columns(z).size() == (is_edge ? 2u : 0u));
  }
  cv::Mat slope(40, 60, CV_32FC1);
  for (int x = 0; x < 60; ++x) slope.col(x).setTo(0.5f + 0.008f * x);  // 8 mm per pixel
  CHECK(zero_columns(slope).empty());
}

TEST_CASE("depth noise: pixels whose normal is more than grazing_deg from the viewing ray are 0", "[synth][depth]") {
  const Mat3 K = camera_matrix(200, 80, 60);
  const cv::Mat z(121, 161, CV_32FC1, cv::Scalar(0.5f));
  // A plane turned 65 deg about the camera's y axis, its normal facing the camera:
  // the angle to the rays runs from about 43 to 87 deg across the image.
  const double tilt = 65.0 * kRadPerDeg;
  const Vec3 normal(-std::sin(tilt), 0.0, -std::cos(tilt));
  const cv::Mat normals(z.size(), CV_32FC3, cv::Scalar(normal.x(), normal.y(), normal.z()));
  DepthSpec d = quiet_noise();
  d.noise.grazing_deg = 75.0;
  REQUIRE(depth_needs_normals(d));
  const cv::Mat q = simulate_depth(z, normals, K, d, 1);
  int dropped = 0, kept = 0, wrong = 0;
  for (int y = 0; y < q.rows; ++y) {
    for (int x = 0; x < q.cols; ++x) {
      const double angle = grazing_angle_deg(normal, ray(K, x, y));
      if (std::abs(angle - 75.0) < 1e-4) continue;  // float normals: too close to call
      const bool zero = q.at<std::uint16_t>(y, x) == 0;
      (zero ? dropped : kept) += 1;
      wrong += zero != (angle > 75.0);
    }
  }
  CHECK(wrong == 0);
  CHECK(dropped > 1000);
  CHECK(kept > 1000);
  CHECK_THROWS_AS(simulate_depth(z, cv::Mat(), K, d, 1), std::invalid_argument);  // the normals are needed
  d.noise.grazing_deg = 90.0;  // off: no normals needed
  CHECK_FALSE(depth_needs_normals(d));
  CHECK(zeros(simulate_depth(z, cv::Mat(), K, d, 1)) == 0);
}

TEST_CASE("depth noise: axial sigma grows as sigma_mm (Z / reference_z_m)^2, reproducible for a seed", "[synth][depth]") {
  const Mat3 K = camera_matrix(200, 100, 100);
  DepthSpec d = quiet_noise();
  d.noise.sigma_mm = 1.5;
  d.noise.reference_z_m = 0.5;
  for (const double z_m : {0.5, 0.8, 1.2}) {
    INFO("Z = " << z_m << " m");
    const cv::Mat z(200, 200, CV_32FC1, cv::Scalar(z_m));
    const cv::Mat q = simulate_depth(z, cv::Mat(), K, d, 11);
    REQUIRE(zeros(q) == 0);
    cv::Mat error_mm;
    q.convertTo(error_mm, CV_64F, d.scale_mm, -1e3 * static_cast<double>(static_cast<float>(z_m)));
    cv::Scalar mean, sd;
    cv::meanStdDev(error_mm, mean, sd);
    const double expected = 1.5 * (z_m / 0.5) * (z_m / 0.5);
    // 40000 samples: the estimate of sigma is good to 0.4 %, its mean to 0.5 % of sigma.
    CHECK(sd[0] == Approx(expected).epsilon(0.02));
    CHECK(std::abs(mean[0]) < 0.02 * expected);
  }
  const cv::Mat z(60, 60, CV_32FC1, cv::Scalar(0.8f));
  const cv::Mat a = simulate_depth(z, cv::Mat(), K, d, 5);
  CHECK(cv::countNonZero(a != simulate_depth(z, cv::Mat(), K, d, 5)) == 0);
  CHECK(cv::countNonZero(a != simulate_depth(z, cv::Mat(), K, d, 6)) > 3000);
  d.noise.sigma_mm = 0.0;  // no noise: the exact depth
  CHECK(cv::countNonZero(simulate_depth(z, cv::Mat(), K, d, 5) != 8000) == 0);
}

TEST_CASE("depth noise: dropout removes that fraction at random and leaves the noise of the rest alone", "[synth][depth]") {
  const Mat3 K = camera_matrix(200, 100, 100);
  const cv::Mat z(200, 200, CV_32FC1, cv::Scalar(0.8f));
  DepthSpec d = quiet_noise();
  d.noise.sigma_mm = 1.5;
  const cv::Mat full = simulate_depth(z, cv::Mat(), K, d, 9);
  d.noise.dropout = 0.2;
  const cv::Mat holes = simulate_depth(z, cv::Mat(), K, d, 9);
  // 40000 pixels: the fraction's standard deviation is 0.002.
  CHECK(zeros(holes) / 40000.0 == Approx(0.2).margin(0.01));
  CHECK(cv::countNonZero((holes != full) & (holes != 0)) == 0);
  CHECK(cv::countNonZero(holes != simulate_depth(z, cv::Mat(), K, d, 10)) > 10000);
}
