#include "tracker/image_ops.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.hpp"

namespace lct {
namespace {

void check_optional(const cv::Mat& m, const cv::Size& size, const char* what) {
  if (!m.empty() && (m.type() != CV_8UC1 || m.size() != size)) {
    std::ostringstream s;
    s << what << " must be empty or CV_8UC1 of size " << size << ", got type " << m.type() << " size " << m.size();
    throw std::logic_error(s.str());
  }
}

/// Pixels p with inside(p), a 4-neighbour with outside(q), no 4-neighbour in
/// `exclude`, away from the image border.
template <typename T>
void boundary(const cv::Mat& labels, const cv::Mat& exclude, const cv::Point& offset,
              std::vector<cv::Point>* out) {
  out->clear();
  const int w = labels.cols, h = labels.rows;
  for (int y = 1; y + 1 < h; ++y) {
    const T* r0 = labels.ptr<T>(y - 1);
    const T* r1 = labels.ptr<T>(y);
    const T* r2 = labels.ptr<T>(y + 1);
    const uchar* e0 = exclude.empty() ? nullptr : exclude.ptr<uchar>(y - 1);
    const uchar* e1 = exclude.empty() ? nullptr : exclude.ptr<uchar>(y);
    const uchar* e2 = exclude.empty() ? nullptr : exclude.ptr<uchar>(y + 1);
    for (int x = 1; x + 1 < w; ++x) {
      if (r1[x] == 0) continue;
      if (r0[x] != 0 && r2[x] != 0 && r1[x - 1] != 0 && r1[x + 1] != 0) continue;
      if (e1 != nullptr && (e0[x] | e2[x] | e1[x - 1] | e1[x + 1]) != 0) continue;
      out->emplace_back(x + offset.x, y + offset.y);
    }
  }
}

}  // namespace

void mask_contour(const cv::Mat& mask, const cv::Mat& exclude, const cv::Point& offset,
                  std::vector<cv::Point>* out) {
  if (out == nullptr) throw std::logic_error("mask_contour: out must not be null");
  if (mask.type() != CV_8UC1) throw std::logic_error("mask_contour: mask must be CV_8UC1");
  check_optional(exclude, mask.size(), "mask_contour: exclude");
  boundary<uchar>(mask, exclude, offset, out);
}

void model_contour(const cv::Mat& link_id, const cv::Mat& occluded, const cv::Point& offset,
                   std::vector<cv::Point>* out) {
  if (out == nullptr) throw std::logic_error("model_contour: out must not be null");
  if (link_id.type() != CV_16UC1) throw std::logic_error("model_contour: link_id must be CV_16UC1");
  check_optional(occluded, link_id.size(), "model_contour: occluded");
  boundary<uint16_t>(link_id, occluded, offset, out);
}

cv::Mat foreground_mask(const cv::Mat& link_id) {
  if (link_id.type() != CV_16UC1) throw std::logic_error("foreground_mask: link_id must be CV_16UC1");
  cv::Mat mask;
  cv::compare(link_id, 0, mask, cv::CMP_NE);
  return mask;
}

namespace {

/// Throws std::logic_error (the caller's bug) unless a and b are CV_8UC1 masks of one size.
void check_mask_pair(const char* what, const cv::Mat& a, const cv::Mat& b) {
  if (a.type() == CV_8UC1 && b.type() == CV_8UC1 && a.size() == b.size()) return;
  std::ostringstream s;
  s << what << ": expected two CV_8UC1 masks of equal size, got types " << a.type() << ", " << b.type() << " sizes "
    << a.size() << ", " << b.size();
  throw std::logic_error(s.str());
}

}  // namespace

double silhouette_iou(const cv::Mat& a_mask, const cv::Mat& b_mask) {
  check_mask_pair("silhouette_iou", a_mask, b_mask);
  long inter = 0, uni = 0;
  for (int y = 0; y < a_mask.rows; ++y) {
    const uchar* a = a_mask.ptr<uchar>(y);
    const uchar* b = b_mask.ptr<uchar>(y);
    for (int x = 0; x < a_mask.cols; ++x) {
      const bool ia = a[x] != 0, ib = b[x] != 0;
      inter += ia && ib;
      uni += ia || ib;
    }
  }
  return uni == 0 ? 0.0 : static_cast<double>(inter) / static_cast<double>(uni);
}

namespace {

/// Over the inside pixels of `mask` (nonzero, CV_8UC1): visit(x, y, edge),
/// edge when some 4-neighbour is outside or off the mask (the border counts
/// as outside).
template <typename Visit>
void for_inside_pixels(const cv::Mat& mask, Visit visit) {
  const int w = mask.cols, h = mask.rows;
  for (int y = 0; y < h; ++y) {
    const uchar* m = mask.ptr<uchar>(y);
    const uchar* up = y > 0 ? mask.ptr<uchar>(y - 1) : nullptr;
    const uchar* down = y + 1 < h ? mask.ptr<uchar>(y + 1) : nullptr;
    for (int x = 0; x < w; ++x) {
      if (m[x] == 0) continue;
      const bool edge = x == 0 || x + 1 == w || !up || !down || m[x - 1] == 0 || m[x + 1] == 0 || up[x] == 0 ||
                        down[x] == 0;
      visit(x, y, edge);
    }
  }
}

}  // namespace

double unconfirmed_gap_px(const cv::Mat& model_mask, const cv::Mat& observed_mask) {
  check_mask_pair("unconfirmed_gap_px", model_mask, observed_mask);
  long unconfirmed = 0, contour = 0;
  for_inside_pixels(model_mask, [&](int x, int y, bool edge) {
    unconfirmed += observed_mask.ptr<uchar>(y)[x] == 0;
    contour += edge;
  });
  return contour == 0 ? 0.0 : static_cast<double>(unconfirmed) / static_cast<double>(contour);
}

double mask_mean_width_px(const cv::Mat& mask) {
  if (mask.type() != CV_8UC1) throw std::logic_error("mask_mean_width_px: mask must be CV_8UC1");
  long area = 0, contour = 0;
  for_inside_pixels(mask, [&](int, int, bool edge) {
    ++area;
    contour += edge;
  });
  return contour == 0 ? 0.0 : 2.0 * static_cast<double>(area) / static_cast<double>(contour);
}

cv::Mat phi_heatmap(const cv::Mat& phi, double range_px) {
  if (phi.type() != CV_32FC1) throw std::logic_error("phi_heatmap: phi must be CV_32FC1");
  if (!(range_px > 0.0)) throw std::logic_error("phi_heatmap: range_px must be > 0");
  cv::Mat out(phi.size(), CV_8UC3);
  const float inv = static_cast<float>(1.0 / range_px);
  for (int y = 0; y < phi.rows; ++y) {
    const float* p = phi.ptr<float>(y);
    const float* pn = phi.ptr<float>(std::min(y + 1, phi.rows - 1));
    cv::Vec3b* o = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < phi.cols; ++x) {
      const bool in = p[x] > 0.0f;
      const bool edge = (x + 1 < phi.cols && (p[x + 1] > 0.0f) != in) || ((pn[x] > 0.0f) != in);
      if (edge) {
        o[x] = cv::Vec3b(0, 0, 0);
        continue;
      }
      const float t = std::isfinite(p[x]) ? std::clamp(p[x] * inv, -1.0f, 1.0f) : 0.0f;
      const uchar fade = cv::saturate_cast<uchar>(255.0f * (1.0f - std::abs(t)));
      o[x] = t > 0.0f ? cv::Vec3b(fade, fade, 255) : cv::Vec3b(255, fade, fade);
    }
  }
  return out;
}

cv::Mat fit_buffer(cv::Mat& storage, int rows, int cols, int type) {
  const std::size_t bytes = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols) * CV_ELEM_SIZE(type);
  if (storage.empty() || storage.total() < bytes) {
    // Some headroom so that a slowly growing ROI does not reallocate often.
    storage.create(1, static_cast<int>(bytes + bytes / 4 + 64), CV_8UC1);
  }
  return cv::Mat(rows, cols, type, storage.data);
}

}  // namespace lct
