#pragma once
/// Level-set silhouette segmentation with a shape prior, eq. 8-9 of the
/// reference paper (local-Gaussian Chan-Vese model of Brox, Rosenhahn and
/// Schmaltz, the paper's [19]).
///
/// Conventions (all lengths in pixels of the full image):
/// - Φ > 0 inside the object (region Ω1), Φ ≤ 0 outside (Ω2); Φ and Φ0 are
///   signed distances in px.
/// - Energy (eq. 9, with the length term carrying a PLUS sign: the paper
///   prints ν|∇H| inside the negated integral, which would reward long
///   contours; [19] and every Chan-Vese variant penalise length):
///     E = −∫ H(Φ) log p1 + (1 − H(Φ)) log p2 dx + ν ∫ |∇H(Φ)| dx
///         + λ ∫ (Φ − Φ0)² dx
///   Gradient descent:
///     ∂Φ/∂t = δ(Φ) (log p1 − log p2 + ν κ) − 2λ (Φ − Φ0),
///     κ = div(∇Φ / |∇Φ|)  (negative on a convex object with Φ > 0 inside).
/// - H(s) = ½ (1 + erf(s / ε)), δ(s) = H'(s) = exp(−s²/ε²) / (ε √π): the erf
///   Heaviside the paper names (not the arctan variant).
/// - log p1 − log p2 is the sum over the three colour channels of the
///   log-likelihood ratio of the local Gaussians, in nats, clamped to
///   ±max_log_ratio. Balance of λ against it: a stretch of contour on the
///   wrong side of the prior contour by d px is pulled over when
///   δ(0)·|log p1 − log p2| > 2λd, i.e. up to d_max = |e| / (2λ ε √π) px:
///   with λ = 0.05 and ε = 1.5 px that is 3.8 px per nat (30 px at the
///   8-nat clamp). The prior therefore holds the contour only where the
///   colours are ambiguous (|e| of about a nat), which is its role.
/// - The prior term is integrated semi-implicitly (unconditionally stable for
///   any λ); data and curvature terms explicitly with time_step.
/// - p1, p2: per-channel Gaussians whose mean and variance at x are those of
///   the window_px × window_px window around x, weighted by H(Φ) (inside) or
///   1 − H(Φ) (outside): normalised box filters of the weighted moments
///   (w·H, w·H·I, w·H·I²) over the whole ROI, re-estimated every stats_every
///   steps (the alternating scheme); σ is floored at min_sigma.
/// - Every reinit_every steps (and after the last) Φ is re-initialised to a
///   signed distance inside the narrow band by vector distance propagation
///   from the sub-pixel zero crossings (the zero level is preserved); without
///   it the erf δ confines the motion of the contour to about ε.
#include <opencv2/core.hpp>

#include "scenarios/tracker_options.hpp"

#include <string>
#include <vector>

namespace lct {

// SegmentationOptions (the tracker options tree): scenarios/tracker_options.hpp.

/// Output of one segmentation. Images have the ROI's size; contour pixels are
/// in FULL-IMAGE pixel coordinates (ROI offset added).
struct SegmentationResult {
  cv::Rect roi;                      ///< region of the full image that phi and mask cover
  cv::Mat phi;                       ///< Φ after the descent, CV_32FC1, px, > 0 inside: a signed distance
                                     ///< within band_px of the zero level, ±ceil(band_px) beyond
                                     ///< (when `distance`; see there)
  cv::Mat mask;                      ///< Φ > 0, CV_8UC1, 255 inside, 0 outside
  std::vector<cv::Point> contour;    ///< inside pixels with a 4-neighbour outside (ROI border excluded)
  int steps = 0;                     ///< descent steps performed (0 when the prior was degenerate)
  bool evolved = false;              ///< false when Φ0 had no inside or no outside pixel, or iterations = 0:
                                     ///< Φ = Φ0 returned
  /// false: segment() was asked not to finish Φ (`finish` = false), so phi
  /// is Φ as the last descent step left it, a signed distance only as of
  /// the last re-initialisation before it, not saturated. Its sign, and so
  /// mask and contour, are those of the finished Φ: a re-initialisation
  /// keeps every pixel's sign. Segmenter::finish_distance finishes it.
  bool distance = true;
};

/// Signed distance (px) of a binary mask (CV_8UC1, nonzero = inside):
/// positive inside, ≤ 0 outside, zero level on the pixel edges between the
/// two (an inside pixel next to an outside one gets +0.5, its neighbour
/// −0.5), exact Euclidean (cv::distanceTransform, DIST_MASK_PRECISE).
/// An all-outside mask gives −(rows + cols) everywhere, all-inside +(rows + cols).
cv::Mat signed_distance(const cv::Mat& mask);

/// The memory of signed_distance's result and scratch images (fit_buffer).
struct SignedDistanceStorage {
  SignedDistanceStorage() = default;
  SignedDistanceStorage(const SignedDistanceStorage&) = delete;  // *phi views it
  SignedDistanceStorage& operator=(const SignedDistanceStorage&) = delete;
  cv::Mat buffers[5];
};
/// The same into *phi, a view of `storage`'s memory (valid until the next
/// call with it): no allocation once the storage has grown to the size.
void signed_distance(const cv::Mat& mask, cv::Mat* phi, SignedDistanceStorage* storage);

/// `bbox` grown by `margin_px` on every side and clipped to the image; may be
/// empty when bbox lies outside the image.
cv::Rect expand_roi(const cv::Rect& bbox, int margin_px, const cv::Size& image_size);

/// Local-Gaussian level-set segmentation with a shape prior (eq. 9). Holds
/// scratch buffers: after the first call for a given ROI size, segment()
/// with a reused result allocates none of its own images or vectors (only
/// cv::boxFilter's internal row buffers remain per call). Not thread-safe;
/// use one per thread (or per camera).
class Segmenter {
 public:
  /// Throws lct::InputError when !options.is_valid().
  explicit Segmenter(const SegmentationOptions& options = SegmentationOptions());
  /// Not copyable: its images are views of its own storage (fit_buffer).
  Segmenter(const Segmenter&) = delete;
  Segmenter& operator=(const Segmenter&) = delete;

  const SegmentationOptions& options() const { return options_; }

  /// Segments `roi` of `image_bgr` (CV_8UC3, undistorted) starting from and
  /// pulled towards `phi0` (CV_32FC1 of roi.size(), signed distance in px of
  /// the projected model silhouette, > 0 inside). `ignore` (empty, or CV_8UC1
  /// of roi.size()) marks pixels where a known static occluder hides the
  /// object: they carry no data term and do not enter the densities.
  /// Writes into *result, reusing its buffers. Throws std::logic_error on
  /// bad types, sizes or a ROI outside the image (the caller's bug),
  /// lct::InputError on a non-finite Φ0.
  /// `iterations` ≥ 0 overrides options().iterations for this call (the
  /// tracker's rounds from a frame's prediction start near the answer:
  /// fewer steps). `near`: such a round, with near_stats_every and
  /// near_reinit_every instead of stats_every and reinit_every.
  /// `finish` = false skips the re-initialisation after the last step and
  /// the saturation beyond the band, which only Φ's values need, not its
  /// sign: the tracker reads the mask and the contour, and Φ only for the
  /// debug heat map (finish_distance, on demand). result->distance says
  /// which was done.
  void segment(const cv::Mat& image_bgr, const cv::Mat& phi0, const cv::Rect& roi,
               SegmentationResult* result, const cv::Mat& ignore = cv::Mat(), int iterations = -1,
               bool near = false, bool finish = true);

  /// Finishes the Φ of an unfinished result (result->distance false) as
  /// segment() with `finish` would have: the same values to the bit. The
  /// result must be the one of this segmenter's last segment() call
  /// (std::logic_error otherwise); a finished result is left alone.
  void finish_distance(SegmentationResult* result);

  /// Convenience overload returning a fresh result.
  SegmentationResult segment(const cv::Mat& image_bgr, const cv::Mat& phi0, const cv::Rect& roi,
                             const cv::Mat& ignore = cv::Mat());

 private:
  void prepare(const cv::Mat& image_bgr, const cv::Rect& roi, const cv::Mat& ignore);
  void update_densities(const cv::Mat& phi);
  void descend(cv::Mat& phi, const cv::Mat& phi0);
  /// Re-initialises Φ in the band; the descent's band becomes |Φ| <
  /// min(band_px, band_eps·ε) (kActiveBandEps, kNearActiveBandEps).
  void reinitialise(cv::Mat& phi, bool full_scan, float band_eps);
  /// The last re-initialisation and the saturation beyond the band (segment's end).
  void finish(cv::Mat& phi, float band_eps);
  void seed_zero_crossings(cv::Mat& phi, bool full_scan, int band_tag);
  void propagate_band(int w, int h, int band_tag, int layers);

  SegmentationOptions options_;
  cv::Mat image_;       ///< ROI colour, CV_32FC3, 0..255
  cv::Mat weight_;      ///< CV_32FC1, 1 = data pixel, 0 = ignored
  cv::Mat moments_w_;   ///< CV_32FC4 (w, w·I), CV_32FC3 (w·I²) per pixel
  cv::Mat moments_w2_;
  cv::Mat total_a_;     ///< box filter of moments_w_ / moments_w2_
  cv::Mat total_b_;
  cv::Mat moments_h_;   ///< CV_32FC4 (wH, wH·I), CV_32FC3 (wH·I²) per pixel
  cv::Mat moments_h2_;
  cv::Mat inside_a_;    ///< box filter of moments_h_ / moments_h2_
  cv::Mat inside_b_;
  /// Per-pixel state of the band re-initialisation, kept together for locality.
  struct BandCell {
    int tag = 0;      ///< generation · 128 + BFS layer; < current generation · 128: not in the band
    float d2 = 0.0f;  ///< squared distance to the nearest zero crossing, px²
    float sx = 0.0f;  ///< that zero crossing, ROI px
    float sy = 0.0f;
  };
  std::vector<BandCell> cells_;
  cv::Size cells_size_;
  int stamp_gen_ = 0;
  cv::Mat log_ratio_;        ///< CV_32FC1 cached log p1 − log p2, nats
  cv::Mat log_ratio_stamp_;  ///< CV_32SC1 density generation of log_ratio_
  int stats_gen_ = 0;
  /// The last segment() call's result while it is unfinished (finish_distance), else null.
  const SegmentationResult* unfinished_ = nullptr;
  float unfinished_band_eps_ = 0.0f;
  std::vector<int> band_;        ///< ROI pixel indices evolved by the descent (|Φ| < min(band_px, band_eps·ε), reinitialise)
  std::vector<int> visited_;     ///< ROI pixel indices of the whole band (within band_px layers)
  std::vector<int> prev_visited_;
  std::vector<int> front_;       ///< BFS scratch
  std::vector<int> next_front_;
  std::vector<float> update_;    ///< new Φ of each band pixel (Jacobi step)
  /// The memory of the ROI-sized images above (fit_buffer), kept at the
  /// largest size seen so that a ROI changing size does not reallocate.
  cv::Mat storage_[12];
};

}  // namespace lct
