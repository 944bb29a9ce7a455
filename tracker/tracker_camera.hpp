#pragma once
/// One camera's image side of the silhouette modality in a tracker round (sect. 2.4 and eq. 8-9 of
/// the reference paper): the rendered model → tracked-link mask, static
/// occluder mask and Φ0 → level-set segmentation → contour correspondences.
/// The silhouette modality (silhouette_modality.hpp) keeps one per camera.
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

/// Splits a render's ids (link k + 1, every label) into the visible
/// tracked-link ids (others 0), the tracked links' mask `fg` (255), and the
/// occluded mask: 255 where a link that is not tracked (a static occluder)
/// is drawn in front of a tracked link of `tracked_ids` (the tracked links'
/// render alone); released, meaning none, when tracked_ids is empty.
void split_link_ids(const cv::Mat& ids, const cv::Mat& tracked_ids, const std::vector<LinkRole>& roles,
                    cv::Mat& link_id, cv::Mat& occluded, cv::Mat& fg);

/// Per-camera state of the image side; owns the segmenter's and the
/// correspondence finder's scratch buffers. Not thread-safe.
class CameraStage {
 public:
  /// `roles`: the role of every link (ids k + 1 of the render are link k).
  /// The options are validated (TrackerOptions::check); throws
  /// std::logic_error otherwise.
  CameraStage(const SegmentationOptions& segmentation, const CorrespondenceOptions& correspondences,
              std::vector<LinkRole> roles);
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
  /// occluder as the ignore mask (eq. 9). `iterations` ≥ 0 overrides
  /// SegmentationOptions::iterations; `near`: a round from the frame's
  /// prediction (Segmenter::segment).
  void segment(const cv::Mat& image_bgr, int iterations = -1, bool near = false);
  /// Correspondences of the current projection and segmentation (cleared first).
  void correspond(const PinholeCamera& camera, std::vector<ContourCorrespondence>* out);
  /// IoU of the tracked-link silhouette of `render` (same ROI as the last
  /// segmentation) with that segmentation; 0 when both are empty.
  double iou_with(const render::RenderOutput& render);
  /// IoU of the current projection's tracked-link silhouette with the last
  /// segmentation (of that projection); 0 when both are empty or none was made.
  double projection_iou() const;
  /// unconfirmed_gap_px of the solved model's tracked-link silhouette
  /// against the last segmentation: of the current projection when
  /// `projection`, else of the render last given to iou_with(). 0 when no
  /// segmentation was made.
  double unconfirmed_gap(bool projection) const;

  const cv::Rect& roi() const;
  bool has_segmentation() const;
  /// Φ of the last segmentation (ROI), px, a signed distance near the
  /// zero level (Segmenter::finish_distance: the segmentation leaves it
  /// unfinished, and the first call finishes it).
  const cv::Mat& phi() const;
  const std::vector<cv::Point>& segmented_contour() const;  ///< full-image px
  /// Contour of the current projection (full-image px).
  std::vector<cv::Point> model_contour_px() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lct
