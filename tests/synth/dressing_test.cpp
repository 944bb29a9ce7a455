#include "synth/dressing.hpp"

#include <set>

#include <catch2/catch.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/core/eigen.hpp>

using namespace lct;
using namespace lct::synth;

TEST_CASE("clutter is deterministic for a seed and differs between seeds", "[dressing]") {
  const cv::Size size(320, 240);
  const cv::Mat a = make_clutter(size, 7), b = make_clutter(size, 7), c = make_clutter(size, 8);
  REQUIRE(a.size() == size);
  REQUIRE(a.type() == CV_8UC3);
  CHECK(cv::norm(a, b, cv::NORM_INF) == 0.0);
  CHECK(cv::norm(a, c, cv::NORM_L1) / a.total() > 10.0);
  // Clutter is not flat: strong local contrast somewhere in every quadrant.
  for (int qy = 0; qy < 2; ++qy) {
    for (int qx = 0; qx < 2; ++qx) {
      cv::Scalar mean, stddev;
      cv::meanStdDev(a(cv::Rect(qx * 160, qy * 120, 160, 120)), mean, stddev);
      CHECK(stddev[0] + stddev[1] + stddev[2] > 30.0);
    }
  }
  CHECK_THROWS_AS(make_clutter(cv::Size(0, 10), 1), std::invalid_argument);
}

TEST_CASE("gaussian noise has the requested sigma", "[dressing]") {
  cv::Mat img(200, 200, CV_8UC3, cv::Scalar::all(128));
  add_gaussian_noise(img, 6.0, 3);
  cv::Scalar mean, stddev;
  cv::meanStdDev(img, mean, stddev);
  for (int ch = 0; ch < 3; ++ch) {
    CHECK(mean[ch] == Approx(128.0).margin(0.2));
    // Noise is quantised to integers (16-bit signed), adding 1/12 of variance.
    CHECK(stddev[ch] == Approx(std::sqrt(36.0 + 1.0 / 12.0)).epsilon(0.03));
  }
  cv::Mat same(10, 10, CV_8UC3, cv::Scalar::all(5));
  add_gaussian_noise(same, 0.0, 1);
  CHECK(cv::countNonZero(same.reshape(1) != 5) == 0);
  CHECK_THROWS_AS(add_gaussian_noise(same, -1.0, 1), std::invalid_argument);
}

TEST_CASE("distortion maps invert OpenCV's distortion model", "[dressing]") {
  Mat3 K;
  K << 500, 0, 319.5, 0, 505, 239.5, 0, 0, 1;
  const std::vector<double> D = {-0.12, 0.03, 0.001, -0.0005, 0.0};
  const cv::Size size(640, 480);
  const DistortionMaps maps = make_distortion_maps(K, D, size);
  cv::Mat Kcv;
  cv::eigen2cv(K, Kcv);
  // For distorted pixels u_d, the map gives ideal pixels u; distorting u with
  // cv::projectPoints must land back on u_d.
  std::vector<cv::Point3d> rays;
  std::vector<cv::Point2d> expected;
  for (int y = 0; y < size.height; y += 37) {
    for (int x = 0; x < size.width; x += 41) {
      const double u = maps.map_x.at<float>(y, x), v = maps.map_y.at<float>(y, x);
      rays.emplace_back((u - K(0, 2)) / K(0, 0), (v - K(1, 2)) / K(1, 1), 1.0);
      expected.emplace_back(x, y);
    }
  }
  std::vector<cv::Point2d> projected;
  cv::projectPoints(rays, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), Kcv, cv::Mat(D), projected);
  double worst = 0.0;
  for (std::size_t i = 0; i < expected.size(); ++i) worst = std::max(worst, cv::norm(projected[i] - expected[i]));
  CHECK(worst < 0.01);
  CHECK_THROWS_AS(make_distortion_maps(K, {0.1, 0.2, 0.3}, size), std::invalid_argument);
}

TEST_CASE("distorting a label image never blends labels", "[dressing]") {
  Mat3 K;
  K << 300, 0, 159.5, 0, 300, 119.5, 0, 0, 1;
  const DistortionMaps maps = make_distortion_maps(K, {-0.2, 0.05, 0, 0}, cv::Size(320, 240));
  cv::Mat labels(240, 320, CV_8UC1, cv::Scalar(0));
  cv::rectangle(labels, cv::Rect(40, 40, 100, 80), cv::Scalar(3), cv::FILLED);
  cv::circle(labels, cv::Point(220, 150), 50, cv::Scalar(7), cv::FILLED);
  const cv::Mat out = apply_distortion(labels, maps);
  std::set<int> values;
  for (int y = 0; y < out.rows; ++y)
    for (int x = 0; x < out.cols; ++x) values.insert(out.at<unsigned char>(y, x));
  CHECK(values == std::set<int>{0, 3, 7});
}

