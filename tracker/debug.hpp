#pragma once
/// Debug dumps of the tracker (`lctrack track --debug-dir DIR`): per frame and
/// camera an overlay (the image with the segmented contour, the projected
/// model contour, the correspondence segments and the mechanism's constraint
/// lines projected) and a heat map of Φ for the silhouette modality, the
/// lines' steps for the region modality, the pairs for the depth modality,
/// so a person can see why a frame went wrong.
#include <filesystem>
#include <vector>

#include <opencv2/core.hpp>

#include "core/camera.hpp"
#include "core/mechanism.hpp"
#include "tracker/correspondences.hpp"
#include "tracker/depth_modality.hpp"
#include "tracker/region_modality.hpp"
#include "tracker/tracker_camera.hpp"

namespace lct {

/// Debug overlay (BGR, the size of `image_bgr`, CV_8UC3 or CV_8UC1): the
/// segmented contour in magenta, the model contour in green, correspondence
/// segments from model_px to image_px in yellow (all full-image pixels).
cv::Mat draw_overlay(const cv::Mat& image_bgr, const std::vector<cv::Point>& segmented_contour,
                     const std::vector<cv::Point>& model_contour_px,
                     const std::vector<ContourCorrespondence>& correspondences);

/// The overlay image of one camera (BGR, the image's size): draw_overlay's
/// contours and correspondence segments plus, in cyan, every point-on-line
/// constraint's line (fixed to link_b, ±`line_half_length_m` around its point
/// closest to the constrained point) and in orange the constrained points, at
/// `state`.
cv::Mat debug_overlay(const cv::Mat& image_bgr, const CameraStage& stage, bool segmented,
                      const std::vector<ContourCorrespondence>& correspondences, const Mechanism& mechanism,
                      const State& state, const PinholeCamera& camera, double line_half_length_m = 0.08);

/// Writes DIR/overlay_c<cam>_<frame>.png and DIR/phi_c<cam>_<frame>.png (the
/// Φ heat map in the ROI, pasted into a black image of the full size). Throws
/// std::runtime_error when a file cannot be written.
void write_debug_images(const std::filesystem::path& dir, int frame, int camera, const cv::Mat& image_bgr,
                        const CameraStage& stage, bool segmented,
                        const std::vector<ContourCorrespondence>& correspondences, const Mechanism& mechanism,
                        const State& state, const PinholeCamera& camera_model);

/// The depth modality's picture of one camera (BGR, the depth image's
/// size): the measured depth in grey (near light, far dark, none black) and
/// each pair of the last round at its pixel, coloured by its point-to-plane
/// distance at `state` (green 0, red: the measured surface in front of the
/// model, blue: behind it, full colour at ±`scale_mm`).
cv::Mat depth_overlay(const cv::Mat& depth_m, const std::vector<DepthPair>& pairs, const Mechanism& mechanism,
                      const State& state, const PinholeCamera& camera, double scale_mm = 3.0);

/// Writes DIR/depth_c<cam>_<frame>.png (depth_overlay). Throws std::runtime_error when it cannot be written.
void write_depth_debug_image(const std::filesystem::path& dir, int frame, int camera, const cv::Mat& depth_m,
                             const std::vector<DepthPair>& pairs, const Mechanism& mechanism, const State& state,
                             const PinholeCamera& camera_model);

/// The region modality's picture of one camera (BGR, the image's size):
/// each line of the last round from its model contour pixel (a dot) to its
/// step, green where the step lies within `agree_px` of the model's
/// contour, red where it lies inside the model (the model claims what the
/// colours call background), blue where it lies outside; the constraints
/// as in debug_overlay, at `state`.
cv::Mat region_overlay(const cv::Mat& image_bgr, const std::vector<RegionModality::Line>& lines, double agree_px,
                       const Mechanism& mechanism, const State& state, const PinholeCamera& camera,
                       double line_half_length_m = 0.08);

/// Writes DIR/region_c<cam>_<frame>.png (region_overlay). Throws std::runtime_error when it cannot be written.
void write_region_debug_image(const std::filesystem::path& dir, int frame, int camera, const cv::Mat& image_bgr,
                              const std::vector<RegionModality::Line>& lines, double agree_px,
                              const Mechanism& mechanism, const State& state, const PinholeCamera& camera_model);

}  // namespace lct
