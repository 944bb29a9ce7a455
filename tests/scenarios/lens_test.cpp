// The lens checks of cameras (core/camera.hpp radial_distortion,
// image_corner_radius, radial_coverage; scenarios check_lens_distortion):
// against cv::projectPoints and the closed form of a fold.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include <opencv2/calib3d.hpp>

#include "core/camera.hpp"
#include "scenarios/scenario.hpp"

using namespace lct;

TEST_CASE("radial_distortion is OpenCV's radial model (cv::projectPoints), rational terms included", "[scenarios][lens]") {
  const std::vector<double> D = {-0.31, 0.12, 0.0, 0.0, -0.02, 0.05, -0.01, 0.003};  // k1 k2 p1 p2 k3 k4 k5 k6
  const cv::Matx33d K(1, 0, 0, 0, 1, 0, 0, 0, 1);
  for (double r : {0.05, 0.3, 0.7, 1.1}) {
    std::vector<cv::Point3d> X{{r, 0.0, 1.0}};
    std::vector<cv::Point2d> x;
    cv::projectPoints(X, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D, x);
    CHECK(radial_distortion(D, r) == Approx(x[0].x).epsilon(1e-12));
  }
}

TEST_CASE("image_corner_radius is the farthest corner's normalised radius", "[scenarios][lens]") {
  Mat3 K = Mat3::Identity();
  K(0, 0) = 600;
  K(1, 1) = 600;
  K(0, 2) = 319.5;
  K(1, 2) = 239.5;
  CHECK(image_corner_radius(K, 640, 480) == Approx(std::hypot(320.0, 240.0) / 600).epsilon(1e-12));
  K(0, 2) = 100;  // off centre: the far corner is on the right
  CHECK(image_corner_radius(K, 640, 480) == Approx(std::hypot(539.5 - 0.0, 240.0) / 600).epsilon(1e-12));
}

TEST_CASE("radial_coverage finds where a lens folds the image, and only inside it", "[scenarios][lens]") {
  // r (1 + k1 r^2) with k1 < 0 stops growing at r = 1 / sqrt(-3 k1), where it reaches 2/3 of that r.
  const double r_fold = 1 / std::sqrt(3.0);
  CHECK(radial_coverage({-1, 0, 0, 0}, 0.5).fold == Approx(r_fold).margin(0.5 / 2000));
  CHECK(radial_coverage({-1, 0, 0, 0}, 0.38).fold < 0);  // the image ends (at 2/3 r_fold = 0.385) before the fold
  CHECK(radial_coverage({0, 0, 0, 0}, 0.8).fold < 0);
  CHECK(radial_coverage({3, 0, 0, 0}, 0.8).fold < 0);                            // strong pincushion: no fold
  CHECK(radial_coverage({-0.45, 0.2, 0.001, -0.001, 0}, 0.667).fold < 0);      // the synth test's barrel lens
  CHECK(radial_coverage({0, 0, 0, 0}, 0.8).reach == Approx(0.8).margin(0.8 / 2000));  // no lens: the corner shows itself
  CHECK(radial_coverage({0, 0, 0, 0, 0, 5, 0, 0}, 0.8).fold > 0);               // a rational term that turns back

  Mat3 K = Mat3::Identity();
  K(0, 0) = K(1, 1) = 60;
  K(0, 2) = 31.5;
  K(1, 2) = 23.5;
  const LensCheck mild = check_lens_distortion({-0.45, 0.2, 0.001, -0.001, 0}, K, 64, 48);
  CHECK(mild.error.empty());
  CHECK(mild.warning.empty());
  const LensCheck folds = check_lens_distortion({-1, 0, 0, 0}, K, 64, 48);
  CHECK_THAT(folds.error, Catch::StartsWith("folds the image: its radial distortion stops growing at normalised radius 0.577 (35 px"));
  CHECK(folds.warning.empty());
  const LensCheck strong = check_lens_distortion({3, 0, 0, 0}, K, 64, 48);
  CHECK(strong.error.empty());
  CHECK_THAT(strong.warning, Catch::Contains("by 55 % of its distance from the principal point (pincushion"));
}
