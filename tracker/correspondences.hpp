#pragma once
/// Contour correspondences (sect. 2.4 of the reference paper): for points on
/// the projected MODEL contour, the closest pixel of the SEGMENTED contour,
/// back-projected to a world ray (Plücker line, eq. 3) and paired with the
/// link-local model point. These are the rows of eq. 7 for the pose solver.
#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "core/camera.hpp"
#include "core/plucker.hpp"
#include "core/pose_solver.hpp"
#include "core/types.hpp"
#include "scenarios/tracker_options.hpp"

namespace lct {

// CorrespondenceOptions (the tracker options tree): scenarios/tracker_options.hpp.

/// One model-point / image-ray pair. Field names match the core solver's
/// Correspondence {link, p_link, ray_world, weight} (core/pose_solver.hpp);
/// to_solver() drops the two pixel fields.
struct ContourCorrespondence {
  int link = -1;                        ///< index of the link (link_id − 1)
  Vec3 p_link = Vec3::Zero();           ///< model surface point in the link's frame, m
  PluckerLine ray_world;                ///< ray through the camera centre and image_px, world frame
  double weight = 1.0;                  ///< robust weight in [0, 1]
  Eigen::Vector2d model_px = Eigen::Vector2d::Zero();  ///< model contour pixel, full-image px
  Eigen::Vector2d image_px = Eigen::Vector2d::Zero();  ///< matched segmented contour pixel, full-image px
};

/// The projected model in one camera, as the renderer delivers it: all
/// images have roi.size().
struct ModelProjection {
  cv::Rect roi;       ///< region of the full image covered by the buffers
  cv::Mat link_id;    ///< CV_16UC1: 0 background, k+1 for tracked link k
  cv::Mat points;     ///< CV_32FC3: link-local surface point under each pixel, m
  cv::Mat occluded;   ///< empty, or CV_8UC1: nonzero where a static occluder hides a tracked link
};

/// Finds the correspondences of one camera. Holds scratch buffers (distance
/// transform, labels, contours); after the first call for a given ROI size
/// none of them is reallocated (cv::distanceTransform keeps its internal
/// buffers per call). Not thread-safe.
class CorrespondenceFinder {
 public:
  /// Throws lct::InputError when !options.is_valid().
  explicit CorrespondenceFinder(const CorrespondenceOptions& options = CorrespondenceOptions());

  const CorrespondenceOptions& options() const { return options_; }

  /// For sampled model contour pixels (tracker/image_ops.hpp model_contour:
  /// link pixels next to unoccluded background) finds the nearest segmented
  /// contour pixel (inside pixels of `segmented_mask` next to outside ones,
  /// except where next to an occluded pixel) through a labelled distance
  /// transform (O(pixels), 5×5 chamfer metric: within 2% of the Euclidean
  /// nearest), drops pairs farther than max_distance_px, and writes one
  /// correspondence per remaining pair into *out (cleared first).
  /// `segmented_mask` is CV_8UC1 of model.roi.size() (SegmentationResult::mask).
  /// Throws std::logic_error on bad types or sizes (the caller's bug).
  void find(const ModelProjection& model, const cv::Mat& segmented_mask, const PinholeCamera& camera,
            std::vector<ContourCorrespondence>* out);

 private:
  CorrespondenceOptions options_;
  cv::Mat targets_;   ///< CV_8UC1: 0 at segmented contour pixels, 255 elsewhere
  cv::Mat distance_;  ///< CV_32FC1 chamfer distance to the nearest target
  cv::Mat labels_;    ///< CV_32SC1 label of the nearest target
  cv::Mat cell_used_; ///< CV_8UC1 one flag per sampling cell
  std::vector<cv::Point> target_px_;      ///< label → ROI pixel
  std::vector<cv::Point> seg_contour_;
  std::vector<cv::Point> model_contour_;
};

/// Convenience wrapper around CorrespondenceFinder::find.
std::vector<ContourCorrespondence> find_correspondences(const ModelProjection& model,
                                                        const cv::Mat& segmented_mask,
                                                        const PinholeCamera& camera,
                                                        const CorrespondenceOptions& options =
                                                            CorrespondenceOptions());

/// The pose solver's correspondence (eq. 5-7) of a contour correspondence.
Correspondence to_solver(const ContourCorrespondence& c);

/// Appends to_solver() of every element of `contour` to *out (the rows of
/// several cameras go into one solve).
void append_to_solver(const std::vector<ContourCorrespondence>& contour, std::vector<Correspondence>* out);

/// Robust weight of an image distance d (px) under `options`
/// (core's robust_weight of d²).
double robust_weight(double distance_px, const CorrespondenceOptions& options);

}  // namespace lct
