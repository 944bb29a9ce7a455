#include "synth/dressing.hpp"

#include <cmath>
#include <stdexcept>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/core/eigen.hpp>

#include "core/camera.hpp"

namespace lct::synth {
namespace {

cv::Scalar random_color(cv::RNG& rng) {
  return cv::Scalar(rng.uniform(0, 256), rng.uniform(0, 256), rng.uniform(0, 256));
}

cv::Point random_point(cv::RNG& rng, cv::Size size, int margin) {
  return {rng.uniform(-margin, size.width + margin), rng.uniform(-margin, size.height + margin)};
}

void vertical_gradient(cv::Mat& img, const cv::Scalar& top, const cv::Scalar& bottom) {
  for (int y = 0; y < img.rows; ++y) {
    const double t = img.rows > 1 ? static_cast<double>(y) / (img.rows - 1) : 0.0;
    img.row(y).setTo(top * (1.0 - t) + bottom * t);
  }
}

}  // namespace

cv::Mat make_clutter(cv::Size size, std::uint64_t seed) {
  if (size.width <= 0 || size.height <= 0) throw std::invalid_argument("make_clutter: empty size");
  cv::RNG rng(seed * 2654435761ULL + 17);
  cv::Mat img(size, CV_8UC3);
  vertical_gradient(img, random_color(rng), random_color(rng));
  const double area_scale = std::sqrt(static_cast<double>(size.area()) / (640.0 * 480.0));
  const int shapes = static_cast<int>(260 * area_scale * area_scale) + 20;
  const int max_extent = std::max(4, static_cast<int>(70 * area_scale));
  for (int i = 0; i < shapes; ++i) {
    const cv::Scalar c = random_color(rng);
    const cv::Point p = random_point(rng, size, max_extent);
    switch (rng.uniform(0, 7) / 2) {  // strokes (case 3) are rarer than areas
      case 0: {
        const cv::Point q = p + cv::Point(rng.uniform(2, max_extent), rng.uniform(2, max_extent));
        cv::rectangle(img, p, q, c, cv::FILLED, cv::LINE_AA);
        break;
      }
      case 1:
        cv::ellipse(img, p, cv::Size(rng.uniform(2, max_extent), rng.uniform(2, max_extent)),
                    rng.uniform(0.0, 180.0), 0, 360, c, cv::FILLED, cv::LINE_AA);
        break;
      case 2: {
        std::vector<cv::Point> poly;
        const int n = rng.uniform(3, 7);
        for (int k = 0; k < n; ++k) poly.push_back(p + cv::Point(rng.uniform(-max_extent, max_extent), rng.uniform(-max_extent, max_extent)));
        cv::fillPoly(img, std::vector<std::vector<cv::Point>>{poly}, c, cv::LINE_AA);
        break;
      }
      default: {
        const cv::Point q = random_point(rng, size, max_extent);
        cv::line(img, p, q, c, rng.uniform(1, std::max(2, max_extent / 8)), cv::LINE_AA);
        break;
      }
    }
  }
  cv::GaussianBlur(img, img, cv::Size(0, 0), 0.8);
  return img;
}

cv::Mat make_plain(cv::Size size, std::uint64_t seed) {
  if (size.width <= 0 || size.height <= 0) throw std::invalid_argument("make_plain: empty size");
  cv::RNG rng(seed * 2654435761ULL + 5);
  cv::Mat img(size, CV_8UC3);
  const double base = rng.uniform(150.0, 180.0);
  vertical_gradient(img, cv::Scalar::all(base + 12), cv::Scalar::all(base - 12));
  return img;
}

void add_gaussian_noise(cv::Mat& bgr, double sigma, std::uint64_t seed) {
  if (!(sigma >= 0.0) || !std::isfinite(sigma)) throw std::invalid_argument("add_gaussian_noise: sigma must be >= 0");
  if (sigma == 0.0) return;
  cv::RNG rng(seed * 6364136223846793005ULL + 1442695040888963407ULL);
  cv::Mat noise(bgr.size(), CV_16SC(bgr.channels()));
  rng.fill(noise, cv::RNG::NORMAL, 0.0, sigma);
  cv::Mat sum;
  cv::add(bgr, noise, sum, cv::noArray(), CV_16SC(bgr.channels()));
  sum.convertTo(bgr, bgr.type());
}

DistortionMaps make_distortion_maps(const Mat3& K, const std::vector<double>& D, cv::Size size) {
  if (!is_opencv_distortion_size(D.size())) throw std::invalid_argument("distortion: expected 4, 5, 8, 12 or 14 coefficients, got " + std::to_string(D.size()));
  cv::Mat Kcv;
  cv::eigen2cv(K, Kcv);
  const cv::Mat Dcv(D, true);
  std::vector<cv::Point2f> distorted;
  distorted.reserve(static_cast<std::size_t>(size.area()));
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) distorted.emplace_back(static_cast<float>(x), static_cast<float>(y));
  std::vector<cv::Point2f> ideal;
  // Iterative inversion of the distortion model; P = K maps back to pixels.
  cv::undistortPoints(distorted, ideal, Kcv, Dcv.reshape(1, 1), cv::noArray(), Kcv,
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-6));
  DistortionMaps maps{cv::Mat(size, CV_32FC1), cv::Mat(size, CV_32FC1)};
  for (int y = 0, i = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x, ++i) {
      maps.map_x.at<float>(y, x) = ideal[i].x;
      maps.map_y.at<float>(y, x) = ideal[i].y;
    }
  }
  return maps;
}

cv::Mat apply_distortion(const cv::Mat& image, const DistortionMaps& maps) {
  cv::Mat out;
  const bool labels = image.depth() == CV_16U || (image.depth() == CV_8U && image.channels() == 1);
  cv::remap(image, out, maps.map_x, maps.map_y, labels ? cv::INTER_NEAREST : cv::INTER_LINEAR,
            cv::BORDER_REPLICATE);
  return out;
}

cv::Mat apply_distortion_to_depth(const cv::Mat& depth, const DistortionMaps& maps) {
  if (depth.channels() != 1) throw std::invalid_argument("apply_distortion_to_depth: expected a single-channel depth image");
  cv::Mat out;
  cv::remap(depth, out, maps.map_x, maps.map_y, cv::INTER_NEAREST, cv::BORDER_CONSTANT, cv::Scalar(0));
  return out;
}

}  // namespace lct::synth
