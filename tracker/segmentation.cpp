#include "tracker/segmentation.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/error.hpp"
#include "tracker/image_ops.hpp"

namespace lct {
namespace {

constexpr float kSqrtPi = 1.77245385091f;
/// Normalised window weight below which a region has no usable local density.
constexpr float kMinRegionWeight = 0.02f;
/// Bound of |κ|, 1/px: curvatures above the pixel scale are discretisation noise.
constexpr float kMaxCurvature = 1.0f;
/// The descent evolves the pixels with |Φ| < kActiveBandEps·ε (δ(3ε) is
/// e^-9 of δ(0)). The band is rebuilt at each re-initialisation only, so
/// between two the zero level moves at most to the band's edge: 3ε = 4.5 px
/// per reinit_every steps.
constexpr float kActiveBandEps = 3.0f;
/// In a round from the frame's prediction (`near`), where the contour has a
/// pixel or two to go: 2ε (δ(2ε) = 1.8% of δ(0)), 3 px per
/// near_reinit_every steps. Measured (640×480 piston, 200 frames): the same
/// angles to 0.001° at 7% less CPU than 3ε.
constexpr float kNearActiveBandEps = 2.0f;
/// Band tags are generation * kLayerTags + BFS layer (layers ≤ 64 < kLayerTags).
constexpr int kLayerTags = 128;


/// Curvature κ = div(∇Φ/|∇Φ|) at (x, y) by central differences, border clamped.
inline float curvature(const float* phi, int w, int h, int x, int y) {
  const int xm = std::max(x - 1, 0), xp = std::min(x + 1, w - 1);
  const int ym = std::max(y - 1, 0), yp = std::min(y + 1, h - 1);
  const float* r0 = phi + ym * w;
  const float* r1 = phi + y * w;
  const float* r2 = phi + yp * w;
  const float c = r1[x];
  const float fx = 0.5f * (r1[xp] - r1[xm]);
  const float fy = 0.5f * (r2[x] - r0[x]);
  const float fxx = r1[xp] - 2.0f * c + r1[xm];
  const float fyy = r2[x] - 2.0f * c + r0[x];
  const float fxy = 0.25f * (r2[xp] - r2[xm] - r0[xp] + r0[xm]);
  const float g2 = fx * fx + fy * fy;
  if (g2 < 1e-6f) return 0.0f;
  const float k = (fxx * fy * fy - 2.0f * fx * fy * fxy + fyy * fx * fx) / (g2 * std::sqrt(g2));
  return std::clamp(k, -kMaxCurvature, kMaxCurvature);
}

}  // namespace

cv::Mat signed_distance(const cv::Mat& mask) {
  cv::Mat phi;
  SignedDistanceStorage storage;
  signed_distance(mask, &phi, &storage);
  return phi.clone();  // not a view of the local storage
}

void signed_distance(const cv::Mat& mask, cv::Mat* out, SignedDistanceStorage* storage) {
  if (mask.empty() || mask.type() != CV_8UC1) {
    throw std::logic_error("signed_distance: expected a non-empty CV_8UC1 mask, got type " +
                     std::to_string(mask.type()) + (mask.empty() ? " (empty)" : ""));
  }
  const int rows = mask.rows, cols = mask.cols;
  cv::Mat& phi = *out;
  phi = fit_buffer(storage->buffers[0], rows, cols, CV_32FC1);
  cv::Mat inside = fit_buffer(storage->buffers[1], rows, cols, CV_8UC1);
  cv::Mat outside = fit_buffer(storage->buffers[2], rows, cols, CV_8UC1);
  cv::compare(mask, 0, inside, cv::CMP_NE);
  const int n_inside = cv::countNonZero(inside);
  const float far = static_cast<float>(rows + cols);
  if (n_inside == 0 || n_inside == static_cast<int>(mask.total())) {
    phi.setTo(n_inside == 0 ? -far : far);
    return;
  }
  cv::bitwise_not(inside, outside);
  cv::Mat d_in = fit_buffer(storage->buffers[3], rows, cols, CV_32FC1);
  cv::Mat d_out = fit_buffer(storage->buffers[4], rows, cols, CV_32FC1);
  cv::distanceTransform(inside, d_in, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  cv::distanceTransform(outside, d_out, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  for (int y = 0; y < mask.rows; ++y) {
    const uchar* m = inside.ptr<uchar>(y);
    const float* a = d_in.ptr<float>(y);
    const float* b = d_out.ptr<float>(y);
    float* p = phi.ptr<float>(y);
    for (int x = 0; x < mask.cols; ++x) p[x] = m[x] ? a[x] - 0.5f : 0.5f - b[x];
  }
}

cv::Rect expand_roi(const cv::Rect& bbox, int margin_px, const cv::Size& image_size) {
  const cv::Rect grown(bbox.x - margin_px, bbox.y - margin_px, bbox.width + 2 * margin_px,
                       bbox.height + 2 * margin_px);
  return grown & cv::Rect(0, 0, image_size.width, image_size.height);
}

Segmenter::Segmenter(const SegmentationOptions& options) : options_(options) {
  std::string why;
  if (!options_.is_valid(&why)) throw InputError("Segmenter: " + why);
}

SegmentationResult Segmenter::segment(const cv::Mat& image_bgr, const cv::Mat& phi0, const cv::Rect& roi,
                                      const cv::Mat& ignore) {
  SegmentationResult result;
  segment(image_bgr, phi0, roi, &result, ignore);
  return result;
}

void Segmenter::segment(const cv::Mat& image_bgr, const cv::Mat& phi0, const cv::Rect& roi,
                        SegmentationResult* result, const cv::Mat& ignore, int iterations, bool near,
                        bool finish) {
  const int stats_every = near ? options_.near_stats_every : options_.stats_every;
  const float band_eps = near ? kNearActiveBandEps : kActiveBandEps;
  const int reinit_every = near ? options_.near_reinit_every : options_.reinit_every;
  const int steps = iterations >= 0 ? iterations : options_.iterations;
  if (result == nullptr) throw std::logic_error("Segmenter::segment: result must not be null");
  if (image_bgr.empty() || image_bgr.type() != CV_8UC3)
    throw std::logic_error("Segmenter::segment: image must be a non-empty CV_8UC3 (BGR) image");
  if (roi.empty() || (roi & cv::Rect(0, 0, image_bgr.cols, image_bgr.rows)) != roi) {
    std::ostringstream s;
    s << "Segmenter::segment: roi " << roi << " must be non-empty and inside the " << image_bgr.cols << "x"
      << image_bgr.rows << " image";
    throw std::logic_error(s.str());
  }
  if (phi0.type() != CV_32FC1 || phi0.size() != roi.size()) {
    std::ostringstream s;
    s << "Segmenter::segment: phi0 must be CV_32FC1 of the roi size " << roi.size() << ", got type "
      << phi0.type() << " size " << phi0.size();
    throw std::logic_error(s.str());
  }
  if (!ignore.empty() && (ignore.type() != CV_8UC1 || ignore.size() != roi.size()))
    throw std::logic_error("Segmenter::segment: ignore mask must be empty or CV_8UC1 of the roi size");
  if (!cv::checkRange(phi0)) throw InputError("Segmenter::segment: phi0 contains NaN or infinite values");

  result->roi = roi;
  result->steps = 0;
  result->evolved = false;
  result->distance = true;
  unfinished_ = nullptr;
  phi0.copyTo(result->phi);
  cv::Mat& phi = result->phi;

  double min_phi = 0.0, max_phi = 0.0;
  cv::minMaxLoc(phi0, &min_phi, &max_phi);
  if (max_phi > 0.0 && min_phi <= 0.0 && steps > 0) {
    prepare(image_bgr, roi, ignore);
    reinitialise(phi, true, band_eps);
    for (int step = 0; step < steps; ++step) {
      if (step % stats_every == 0) update_densities(phi);
      descend(phi, phi0);
      if ((step + 1) % reinit_every == 0 && step + 1 < steps) reinitialise(phi, false, band_eps);
    }
    if (finish) {
      this->finish(phi, band_eps);
    } else {
      result->distance = false;
      unfinished_ = result;
      unfinished_band_eps_ = band_eps;
    }
    result->steps = steps;
    result->evolved = true;
  }
  cv::compare(phi, 0.0, result->mask, cv::CMP_GT);
  mask_contour(result->mask, cv::Mat(), roi.tl(), &result->contour);
}

void Segmenter::finish(cv::Mat& phi, float band_eps) {
  reinitialise(phi, false, band_eps);
  // Beyond the band Φ only knows its sign: saturate it at ±ceil(band_px).
  const float far = static_cast<float>(std::ceil(options_.band_px));
  const int band_tag = stamp_gen_ * kLayerTags;
  float* p = phi.ptr<float>();
  const int n = phi.rows * phi.cols;
  for (int i = 0; i < n; ++i) {
    const float a = cells_[i].tag >= band_tag ? std::min(std::abs(p[i]), far) : far;
    p[i] = p[i] > 0.0f ? a : -a;
  }
}

void Segmenter::finish_distance(SegmentationResult* result) {
  if (result == nullptr) throw std::logic_error("Segmenter::finish_distance: result must not be null");
  if (result->distance) return;
  if (result != unfinished_)
    throw std::logic_error("Segmenter::finish_distance: the result is not this segmenter's last segment()'s");
  finish(result->phi, unfinished_band_eps_);
  result->distance = true;
  unfinished_ = nullptr;
}

void Segmenter::prepare(const cv::Mat& image_bgr, const cv::Rect& roi, const cv::Mat& ignore) {
  const int w = roi.width, h = roi.height;
  image_ = fit_buffer(storage_[0], h, w, CV_32FC3);
  image_bgr(roi).convertTo(image_, CV_32FC3);
  weight_ = fit_buffer(storage_[1], h, w, CV_32FC1);
  moments_w_ = fit_buffer(storage_[2], h, w, CV_32FC4);
  moments_w2_ = fit_buffer(storage_[3], h, w, CV_32FC3);
  total_a_ = fit_buffer(storage_[4], h, w, CV_32FC4);
  total_b_ = fit_buffer(storage_[5], h, w, CV_32FC3);
  moments_h_ = fit_buffer(storage_[6], h, w, CV_32FC4);
  moments_h2_ = fit_buffer(storage_[7], h, w, CV_32FC3);
  inside_a_ = fit_buffer(storage_[8], h, w, CV_32FC4);
  inside_b_ = fit_buffer(storage_[9], h, w, CV_32FC3);
  for (int y = 0; y < h; ++y) {
    const cv::Vec3f* im = image_.ptr<cv::Vec3f>(y);
    const uchar* ig = ignore.empty() ? nullptr : ignore.ptr<uchar>(y);
    float* wt = weight_.ptr<float>(y);
    cv::Vec4f* a = moments_w_.ptr<cv::Vec4f>(y);
    cv::Vec3f* b = moments_w2_.ptr<cv::Vec3f>(y);
    for (int x = 0; x < w; ++x) {
      const float wx = (ig != nullptr && ig[x] != 0) ? 0.0f : 1.0f;
      const cv::Vec3f& c = im[x];
      wt[x] = wx;
      a[x] = cv::Vec4f(wx, wx * c[0], wx * c[1], wx * c[2]);
      b[x] = cv::Vec3f(wx * c[0] * c[0], wx * c[1] * c[1], wx * c[2] * c[2]);
    }
  }
  const cv::Size k(options_.window_px, options_.window_px);
  cv::boxFilter(moments_w_, total_a_, -1, k, cv::Point(-1, -1), true, cv::BORDER_REPLICATE);
  cv::boxFilter(moments_w2_, total_b_, -1, k, cv::Point(-1, -1), true, cv::BORDER_REPLICATE);

  if (cells_size_ != roi.size()) {
    cells_size_ = roi.size();
    cells_.assign(static_cast<size_t>(w) * h, BandCell());
    stamp_gen_ = 0;
    log_ratio_ = fit_buffer(storage_[10], h, w, CV_32FC1);
    log_ratio_stamp_ = fit_buffer(storage_[11], h, w, CV_32SC1);
    log_ratio_stamp_.setTo(0);
    stats_gen_ = 0;
  }
}

void Segmenter::update_densities(const cv::Mat& phi) {
  const int w = phi.cols, h = phi.rows;
  const float eps = static_cast<float>(options_.heaviside_eps_px);
  const float cut = 3.0f * eps;
  for (int y = 0; y < h; ++y) {
    const float* p = phi.ptr<float>(y);
    const cv::Vec4f* a = moments_w_.ptr<cv::Vec4f>(y);
    const cv::Vec3f* b = moments_w2_.ptr<cv::Vec3f>(y);
    cv::Vec4f* ha = moments_h_.ptr<cv::Vec4f>(y);
    cv::Vec3f* hb = moments_h2_.ptr<cv::Vec3f>(y);
    for (int x = 0; x < w; ++x) {
      const float s = p[x];
      const float hv = s >= cut ? 1.0f : (s <= -cut ? 0.0f : 0.5f * (1.0f + std::erf(s / eps)));
      ha[x] = a[x] * hv;
      hb[x] = b[x] * hv;
    }
  }
  if (stats_gen_ == std::numeric_limits<int>::max()) {
    log_ratio_stamp_.setTo(0);
    stats_gen_ = 0;
  }
  ++stats_gen_;
  const cv::Size k(options_.window_px, options_.window_px);
  cv::boxFilter(moments_h_, inside_a_, -1, k, cv::Point(-1, -1), true, cv::BORDER_REPLICATE);
  cv::boxFilter(moments_h2_, inside_b_, -1, k, cv::Point(-1, -1), true, cv::BORDER_REPLICATE);
}

void Segmenter::descend(cv::Mat& phi, const cv::Mat& phi0) {
  const int w = phi.cols, h = phi.rows;
  const float eps = static_cast<float>(options_.heaviside_eps_px);
  const float inv_eps2 = 1.0f / (eps * eps);
  const float delta_scale = 1.0f / (eps * kSqrtPi);
  const float dt = static_cast<float>(options_.time_step);
  const float nu = static_cast<float>(options_.nu);
  const float prior = 2.0f * static_cast<float>(options_.lambda) * dt;
  const float inv_prior = 1.0f / (1.0f + prior);
  const float var_floor = static_cast<float>(options_.min_sigma * options_.min_sigma);
  const float clamp_e = static_cast<float>(options_.max_log_ratio);
  float* p = phi.ptr<float>();
  const float* p0 = phi0.ptr<float>();
  const cv::Vec3f* im = image_.ptr<cv::Vec3f>();
  const float* wt = weight_.ptr<float>();
  const cv::Vec4f* ta = total_a_.ptr<cv::Vec4f>();
  const cv::Vec3f* tb = total_b_.ptr<cv::Vec3f>();
  const cv::Vec4f* ia = inside_a_.ptr<cv::Vec4f>();
  const cv::Vec3f* ib = inside_b_.ptr<cv::Vec3f>();

  float* log_ratio = log_ratio_.ptr<float>();
  int* log_ratio_stamp = log_ratio_stamp_.ptr<int>();
  const int gen = stats_gen_;

  // log p1 − log p2 at pixel i from the box-filtered moments (local
  // Gaussians per channel), cached until the densities are re-estimated.
  auto data_term = [&](int i) {
    if (log_ratio_stamp[i] == gen) return log_ratio[i];
    float e = 0.0f;
    const float s_in = ia[i][0];
    const float s_out = ta[i][0] - s_in;
    if (wt[i] > 0.0f && s_in > kMinRegionWeight && s_out > kMinRegionWeight) {
      const float r_in = 1.0f / s_in, r_out = 1.0f / s_out;
      float var_ratio = 1.0f;
      for (int c = 0; c < 3; ++c) {
        const float mu1 = ia[i][c + 1] * r_in;
        const float mu2 = (ta[i][c + 1] - ia[i][c + 1]) * r_out;
        const float v1 = std::max(ib[i][c] * r_in - mu1 * mu1, var_floor);
        const float v2 = std::max((tb[i][c] - ib[i][c]) * r_out - mu2 * mu2, var_floor);
        const float d1 = im[i][c] - mu1, d2 = im[i][c] - mu2;
        e += 0.5f * (d2 * d2 / v2 - d1 * d1 / v1);
        var_ratio *= v2 / v1;
      }
      e += 0.5f * std::log(var_ratio);
      e = std::clamp(e, -clamp_e, clamp_e) * wt[i];
    }
    log_ratio_stamp[i] = gen;
    log_ratio[i] = e;
    return e;
  };

  update_.resize(band_.size());
  for (size_t n = 0; n < band_.size(); ++n) {
    const int i = band_[n];
    const int y = i / w, x = i - y * w;
    const float s = p[i];
    const float delta = delta_scale * std::exp(-s * s * inv_eps2);
    const float e = data_term(i);
    const float kappa = nu > 0.0f ? curvature(p, w, h, x, y) : 0.0f;
    update_[n] = (s + dt * delta * (e + nu * kappa) + prior * p0[i]) * inv_prior;
  }
  for (size_t n = 0; n < band_.size(); ++n) p[band_[n]] = update_[n];
}

void Segmenter::seed_zero_crossings(cv::Mat& phi, bool full_scan, int band_tag) {
  const int w = phi.cols, h = phi.rows;
  const float* p = phi.ptr<float>();
  BandCell* cell = cells_.data();
  // Layer 0: pixels with a 4-neighbour across the zero level; seed = the
  // nearest linearly interpolated zero crossing on their four edges. Only
  // band pixels change sign in a descent step, and only those within about
  // τ·δ(0)·max_log_ratio of the zero level, so after the first call the
  // previous band is scanned (a missed interface pixel next to the band is
  // still reached through its detected neighbour in layer 1).
  front_.clear();
  auto interface_pixel = [&](int i) {
    const int y = i / w, x = i - y * w;
    const float a = p[i];
    const bool in = a > 0.0f;
    float best = 2.0f;
    cv::Vec2f best_pt;
    auto edge = [&](int j, float dx, float dy) {
      const float b = p[j];
      if ((b > 0.0f) == in) return;
      const float t = a / (a - b);
      if (t < best) {
        best = t;
        best_pt = cv::Vec2f(x + t * dx, y + t * dy);
      }
    };
    if (x > 0) edge(i - 1, -1.0f, 0.0f);
    if (x + 1 < w) edge(i + 1, 1.0f, 0.0f);
    if (y > 0) edge(i - w, 0.0f, -1.0f);
    if (y + 1 < h) edge(i + w, 0.0f, 1.0f);
    if (best <= 1.0f) {
      cell[i] = BandCell{band_tag, best * best, best_pt[0], best_pt[1]};
      front_.push_back(i);
    }
  };
  if (full_scan) {
    visited_.clear();
    for (int y = 0; y < h; ++y) {
      const float* r0 = p + std::max(y - 1, 0) * w;
      const float* r1 = p + y * w;
      const float* r2 = p + std::min(y + 1, h - 1) * w;
      for (int x = 0; x < w; ++x) {
        const bool in = r1[x] > 0.0f;
        if ((r0[x] > 0.0f) == in && (r2[x] > 0.0f) == in && (r1[std::max(x - 1, 0)] > 0.0f) == in &&
            (r1[std::min(x + 1, w - 1)] > 0.0f) == in)
          continue;
        interface_pixel(y * w + x);
      }
    }
  } else {
    for (const int i : visited_) interface_pixel(i);
  }
  // A crossing of a neighbouring interface pixel may be nearer (diagonal fronts).
  for (const int i : front_) {
    const int y = i / w, x = i - y * w;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const int xx = x + dx, yy = y + dy;
        if ((dx == 0 && dy == 0) || xx < 0 || yy < 0 || xx >= w || yy >= h) continue;
        const int j = yy * w + xx;
        if (cell[j].tag != band_tag) continue;
        const float sx = cell[j].sx, sy = cell[j].sy;
        const float ex = sx - x, ey = sy - y;
        const float d = ex * ex + ey * ey;
        if (d < cell[i].d2) {
          cell[i].d2 = d;
          cell[i].sx = sx;
          cell[i].sy = sy;
        }
      }
    }
  }
}

void Segmenter::propagate_band(int w, int h, int band_tag, int layers) {
  BandCell* cell = cells_.data();
  // Pixels of the previous band that leave it: at least `layers` px from Φ = 0.
  std::swap(visited_, prev_visited_);
  visited_.clear();
  for (const int i : front_) visited_.push_back(i);
  // Layers 1..L: vector propagation of the nearest seed over 8-neighbours.
  const int offsets[8] = {-w - 1, -w, -w + 1, -1, 1, w - 1, w, w + 1};
  const int off_x[8] = {-1, 0, 1, -1, 1, -1, 0, 1};
  const int off_y[8] = {-1, -1, -1, 0, 0, 1, 1, 1};
  for (int k = 1; k <= layers && !front_.empty(); ++k) {
    next_front_.clear();
    const int tag_k = band_tag + k;
    for (const int i : front_) {
      const int y = i / w, x = i - y * w;
      const float sx = cell[i].sx, sy = cell[i].sy;
      const bool inner = x > 0 && y > 0 && x + 1 < w && y + 1 < h;
      for (int n = 0; n < 8; ++n) {
        const int xx = x + off_x[n], yy = y + off_y[n];
        if (!inner && (xx < 0 || yy < 0 || xx >= w || yy >= h)) continue;
        const int j = i + offsets[n];
        const float ex = sx - xx, ey = sy - yy;
        const float d = ex * ex + ey * ey;
        BandCell& c = cell[j];
        if (c.tag < band_tag) {
          c = BandCell{tag_k, d, sx, sy};
          next_front_.push_back(j);
        } else if (c.tag == tag_k && d < c.d2) {
          c.d2 = d;
          c.sx = sx;
          c.sy = sy;
        }
      }
    }
    std::swap(front_, next_front_);
    for (const int j : front_) visited_.push_back(j);
  }
}

void Segmenter::reinitialise(cv::Mat& phi, bool full_scan, float band_eps) {
  const int w = phi.cols, h = phi.rows;
  float* p = phi.ptr<float>();
  BandCell* cell = cells_.data();
  if (stamp_gen_ >= std::numeric_limits<int>::max() / kLayerTags - 1) {
    std::fill(cells_.begin(), cells_.end(), BandCell());
    stamp_gen_ = 0;
  }
  const int gen = ++stamp_gen_;
  const int band_tag = gen * kLayerTags;  // tag of layer k: band_tag + k; older bands are smaller
  const int layers = static_cast<int>(std::ceil(options_.band_px));
  const float active = std::min(static_cast<float>(options_.band_px),
                                 band_eps * static_cast<float>(options_.heaviside_eps_px));

  seed_zero_crossings(phi, full_scan, band_tag);
  propagate_band(phi.cols, phi.rows, band_tag, layers);
  // Write the signed distance. The descent band keeps only the pixels where
  // δ(Φ) is not negligible (|Φ| < band_eps·ε): the others are rewritten here after
  // every step whatever the descent does to them.
  band_.clear();
  for (const int i : visited_) {
    const float d = std::sqrt(cell[i].d2);
    // An inside pixel keeps a positive Φ even where its nearest crossing
    // rounds onto its own centre (d = 0, from a neighbour's crossing at
    // t ≈ 1): the re-initialisation moves no pixel across the zero level.
    // The smallest normal float, not a denormal, which FTZ would flush.
    p[i] = p[i] > 0.0f ? std::max(d, std::numeric_limits<float>::min()) : -d;
    if (d < active) band_.push_back(i);
  }
  const float far = static_cast<float>(layers);
  auto clamp_far = [&](int i) {
    if (cell[i].tag >= band_tag) return;
    if (p[i] > 0.0f) p[i] = std::max(p[i], far);
    else p[i] = std::min(p[i], -far);
  };
  if (full_scan) {
    for (int i = 0; i < w * h; ++i) clamp_far(i);
  } else {
    for (const int i : prev_visited_) clamp_far(i);
  }
}

}  // namespace lct
