#pragma once
/// Synthetic test images for the segmentation and correspondence tests and
/// benchmarks: a dark crank-and-rod silhouette (crank disc, crank arm, rod,
/// piston) on a cluttered, noisy background, drawn with OpenCV at a given
/// crank angle so that a prior can be the same shape at a wrong angle.
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <random>

namespace lct::test {

struct CrankShape {
  cv::Point2d crank_center{300.0, 300.0};  ///< px
  double crank_radius = 45.0;              ///< crank pin radius, px
  double disc_radius = 28.0;               ///< px
  double rod_length = 150.0;               ///< px
  double rod_width = 16.0;                 ///< px
  cv::Size2d piston{44.0, 36.0};           ///< px
};

/// Draws the crank mechanism at crank angle `theta_rad` into `dst` with colour
/// `color`, shifted by `shift` px. The piston slides on the vertical line
/// through the crank centre, above it.
inline void draw_crank(cv::Mat& dst, const CrankShape& s, double theta_rad, const cv::Scalar& color,
                       const cv::Point2d& shift = {0.0, 0.0}) {
  constexpr int kShift = 4;  // sub-pixel bits of OpenCV's drawing
  const double scale = 1 << kShift;
  auto fp = [&](const cv::Point2d& p) {
    return cv::Point(cvRound((p.x + shift.x) * scale), cvRound((p.y + shift.y) * scale));
  };
  const cv::Point2d c = s.crank_center;
  const cv::Point2d pin(c.x + s.crank_radius * std::sin(theta_rad), c.y - s.crank_radius * std::cos(theta_rad));
  const double dx = pin.x - c.x;
  const double wrist_y = pin.y - std::sqrt(s.rod_length * s.rod_length - dx * dx);
  const cv::Point2d wrist(c.x, wrist_y);
  cv::circle(dst, fp(c), cvRound(s.disc_radius * scale), color, cv::FILLED, cv::LINE_8, kShift);
  cv::line(dst, fp(c), fp(pin), color, 2 * cvRound(s.rod_width * 0.75), cv::LINE_8, kShift);
  cv::circle(dst, fp(pin), cvRound(0.8 * s.rod_width * scale), color, cv::FILLED, cv::LINE_8, kShift);
  cv::line(dst, fp(pin), fp(wrist), color, cvRound(s.rod_width), cv::LINE_8, kShift);
  const cv::Point2d tl(wrist.x - 0.5 * s.piston.width, wrist.y - 0.6 * s.piston.height);
  const cv::Point2d br(wrist.x + 0.5 * s.piston.width, wrist.y + 0.4 * s.piston.height);
  cv::rectangle(dst, fp(tl), fp(br), color, cv::FILLED, cv::LINE_8, kShift);
}

/// Ground-truth mask (CV_8UC1, 255 inside) of the crank at `theta_rad`.
inline cv::Mat crank_mask(const cv::Size& size, const CrankShape& s, double theta_rad,
                          const cv::Point2d& shift = {0.0, 0.0}) {
  cv::Mat m = cv::Mat::zeros(size, CV_8UC1);
  draw_crank(m, s, theta_rad, cv::Scalar(255), shift);
  return m;
}

/// Background with `n_clutter` random coloured rectangles and circles,
/// none of them darker than 70 in every channel (so the dark object stays
/// separable), then the object (dark grey, value 35..45) pasted with `mask`,
/// then Gaussian noise of sigma `noise` grey levels. CV_8UC3.
inline cv::Mat cluttered_scene(const cv::Mat& mask, unsigned seed, int n_clutter = 60, double noise = 8.0) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> ux(0, mask.cols - 1), uy(0, mask.rows - 1), usz(10, 70), uc(0, 255);
  cv::Mat img(mask.size(), CV_8UC3, cv::Scalar(150, 140, 130));
  for (int i = 0; i < n_clutter; ++i) {
    cv::Scalar col(uc(rng), uc(rng), uc(rng));
    if (col[0] < 70 && col[1] < 70 && col[2] < 70) col[uc(rng) % 3] = 70 + uc(rng) % 186;
    const cv::Point p(ux(rng), uy(rng));
    if (i % 2 == 0) cv::rectangle(img, p, p + cv::Point(usz(rng), usz(rng)), col, cv::FILLED);
    else cv::circle(img, p, usz(rng) / 2, col, cv::FILLED);
  }
  cv::Mat object(mask.size(), CV_8UC3, cv::Scalar(40, 40, 40));
  object.copyTo(img, mask);
  cv::Mat n(mask.size(), CV_16SC3);
  cv::RNG noise_rng(seed + 1);
  noise_rng.fill(n, cv::RNG::NORMAL, 0.0, noise);
  cv::Mat out;
  img.convertTo(out, CV_16SC3);
  out += n;
  out.convertTo(out, CV_8UC3);
  return out;
}

}  // namespace lct::test
