#include "tracker/colour_model.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace lct {
namespace {

constexpr int kShift = 4;  // 16 bins per channel
constexpr int kBins = 256 >> kShift;
constexpr int kSize = kBins * kBins * kBins;

void check(const cv::Mat& image_bgr, const cv::Rect& roi, const cv::Mat& inside, const char* what) {
  if (image_bgr.type() != CV_8UC3) throw std::logic_error(std::string(what) + ": image_bgr must be CV_8UC3");
  if (roi.empty() || (roi & cv::Rect(0, 0, image_bgr.cols, image_bgr.rows)) != roi)
    throw std::logic_error(std::string(what) + ": roi must be a non-empty part of the image");
  if (inside.type() != CV_8UC1 || inside.size() != roi.size())
    throw std::logic_error(std::string(what) + ": inside must be CV_8UC1 of the roi size");
}

}  // namespace

ColourModel::ColourModel()
    : object_(kSize, 0.0f), background_(kSize, 0.0f), posterior_(kSize, 0.5f), scratch_object_(kSize),
      scratch_background_(kSize) {}

int ColourModel::bin(const uchar* bgr) {
  return ((bgr[0] >> kShift) * kBins + (bgr[1] >> kShift)) * kBins + (bgr[2] >> kShift);
}

void ColourModel::update(const cv::Mat& image_bgr, const cv::Rect& roi, const cv::Mat& inside, double rate) {
  check(image_bgr, roi, inside, "ColourModel::update");
  if (!(rate > 0.0 && rate <= 1.0)) throw std::logic_error("ColourModel::update: rate must be in (0, 1]");
  std::fill(scratch_object_.begin(), scratch_object_.end(), 0.0f);
  std::fill(scratch_background_.begin(), scratch_background_.end(), 0.0f);
  int n_obj = 0, n_bg = 0;
  for (int y = 0; y < roi.height; ++y) {
    const uchar* px = image_bgr.ptr<uchar>(roi.y + y) + 3 * roi.x;
    const uchar* in = inside.ptr<uchar>(y);
    for (int x = 0; x < roi.width; ++x, px += 3) {
      if (in[x]) {
        scratch_object_[bin(px)] += 1.0f;
        ++n_obj;
      } else {
        scratch_background_[bin(px)] += 1.0f;
        ++n_bg;
      }
    }
  }
  if (n_obj == 0 || n_bg == 0) return;
  const float a = ready_ ? static_cast<float>(rate) : 1.0f;
  const float so = a / static_cast<float>(n_obj), sb = a / static_cast<float>(n_bg);
  for (int b = 0; b < kSize; ++b) {
    object_[b] = (1.0f - a) * object_[b] + so * scratch_object_[b];
    background_[b] = (1.0f - a) * background_[b] + sb * scratch_background_[b];
    const float sum = object_[b] + background_[b];
    posterior_[b] = sum > 0.0f ? object_[b] / sum : 0.5f;
  }
  ready_ = true;
}

double ColourModel::score(const cv::Mat& image_bgr, const cv::Rect& roi, const cv::Mat& inside) const {
  check(image_bgr, roi, inside, "ColourModel::score");
  if (!ready_) return -1.0;
  double sum_in = 0.0, sum_out = 0.0;
  int n_in = 0, n_out = 0;
  for (int y = 0; y < roi.height; ++y) {
    const uchar* px = image_bgr.ptr<uchar>(roi.y + y) + 3 * roi.x;
    const uchar* in = inside.ptr<uchar>(y);
    for (int x = 0; x < roi.width; ++x, px += 3) {
      const float p = posterior_[bin(px)];
      if (in[x]) {
        sum_in += p;
        ++n_in;
      } else {
        sum_out += p;
        ++n_out;
      }
    }
  }
  if (n_in == 0 || n_out == 0) return -1.0;
  return sum_in / n_in - sum_out / n_out;
}

double ColourModel::separation(const cv::Mat& image_bgr, const cv::Rect& roi, const cv::Mat& inside) {
  check(image_bgr, roi, inside, "ColourModel::separation");
  constexpr int kCoarseShift = 5;  // 8 bins per channel: a few hundred pixels fill them
  constexpr int kCoarseBins = 256 >> kCoarseShift;
  std::array<float, kCoarseBins * kCoarseBins * kCoarseBins> h_in{}, h_out{};
  int n_in = 0, n_out = 0;
  for (int y = 0; y < roi.height; ++y) {
    const uchar* px = image_bgr.ptr<uchar>(roi.y + y) + 3 * roi.x;
    const uchar* in = inside.ptr<uchar>(y);
    for (int x = 0; x < roi.width; ++x, px += 3) {
      const int b = ((px[0] >> kCoarseShift) * kCoarseBins + (px[1] >> kCoarseShift)) * kCoarseBins + (px[2] >> kCoarseShift);
      if (in[x]) {
        h_in[b] += 1.0f;
        ++n_in;
      } else {
        h_out[b] += 1.0f;
        ++n_out;
      }
    }
  }
  if (n_in == 0 || n_out == 0) return 0.0;
  double bc = 0.0;
  for (std::size_t b = 0; b < h_in.size(); ++b) bc += std::sqrt(static_cast<double>(h_in[b]) * h_out[b]);
  return std::clamp(1.0 - bc / std::sqrt(static_cast<double>(n_in) * n_out), 0.0, 1.0);
}

}  // namespace lct
