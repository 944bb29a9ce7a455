#pragma once
/// One camera's image side of a tracker iteration (sect. 2.4 and eq. 8-9 of
/// the reference paper): the rendered model → tracked-link mask, static
/// occluder mask and Φ0 → level-set segmentation → contour correspondences.
/// The solver side (tracker.cpp) talks to this stage through the plain types
/// below, so the segmentation and correspondence headers stay out of the
/// tracker's public interface.
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "core/camera.hpp"
#include "core/mechanism.hpp"
#include "core/plucker.hpp"
#include "core/types.hpp"
#include "render/renderer.hpp"
#include "tracker/correspondences.hpp"
#include "tracker/segmentation.hpp"

namespace lct {

/// Options of the image side: the segmentation and the correspondence search.
struct CameraStageOptions {
  SegmentationOptions segmentation;  ///< .iterations: level-set steps of a frame's first outer round
  /// Level-set steps in the later outer rounds of a frame, ≥ 0; 0: as many
  /// as the first (segmentation.iterations). Measured: 4 steps keep the
  /// piston's accuracy but the contour then no longer drifts off a model
  /// left on empty background, so an object leaving the view is not reported
  /// lost (tests/tracking "an object leaving the view"): hence 0.
  int refine_iterations = 0;
  double max_distance_px = 12.0;  ///< correspondences farther apart are dropped, px
  int sample_stride_px = 2;       ///< model contour sampled once per stride×stride cell, px
  bool huber = true;              ///< Huber weights on the image distance (false: all 1)
  double robust_scale_px = 3.0;   ///< scale of the Huber weight, px

  bool is_valid(std::string* why) const;
};

/// Per-camera state of the image side; owns the segmenter's and the
/// correspondence finder's scratch buffers. Not thread-safe.
class CameraStage {
 public:
  /// `roles`: the role of every link (ids k + 1 of the render are link k).
  CameraStage(const CameraStageOptions& options, std::vector<LinkRole> roles);
  ~CameraStage();
  CameraStage(CameraStage&&) noexcept;
  CameraStage& operator=(CameraStage&&) noexcept;

  /// Takes two renders of the model in the same ROI: `full` with every link,
  /// every label (tracked_ids_only = false) and the surface points, `tracked`
  /// with the ids of the tracked links alone (empty when the mechanism has no
  /// static occluder). Derives the visible
  /// tracked-link ids, the silhouette, and the occluded mask: pixels where a
  /// static occluder is in FRONT of a tracked link (there the silhouette edge
  /// is an occlusion edge; where the occluder is behind, it is background).
  /// Returns false when no tracked link is visible (empty silhouette).
  bool set_projection(const render::RenderOutput& full, const render::RenderOutput& tracked);
  /// Segments `image_bgr` (undistorted, full image) in the projection's ROI
  /// from Φ0 = signed distance of the projected silhouette, with the static
  /// occluder as the ignore mask (eq. 9).
  /// `refine`: a later round of the frame (refine_iterations steps).
  void segment(const cv::Mat& image_bgr, bool refine = false);
  /// Correspondences of the current projection and segmentation (cleared first).
  void correspond(const PinholeCamera& camera, std::vector<ContourCorrespondence>* out);
  /// IoU of the tracked-link silhouette of `render` (same ROI as the last
  /// segmentation) with that segmentation; 0 when both are empty.
  double iou_with(const render::RenderOutput& render);
  /// IoU of the current projection's tracked-link silhouette with the last
  /// segmentation (of that projection); 0 when both are empty or none was made.
  double projection_iou() const;

  const cv::Rect& roi() const;
  bool has_segmentation() const;
  const cv::Mat& phi() const;                         ///< Φ of the last segmentation (ROI), px
  const std::vector<cv::Point>& segmented_contour() const;  ///< full-image px
  /// Contour of the current projection (full-image px).
  std::vector<cv::Point> model_contour_px() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lct
