#pragma once
/// The depth modality: the measured depth of an RGB-D camera against the
/// rendered model, as point-to-plane rows of the same chain solve as the
/// silhouette's point-on-ray rows and the point-on-line constraint rows.
///
/// Per camera and outer round it samples the model's rendered pixels (once
/// per DepthOptions::stride_px cell) and pairs each with the measured point
/// of the same pixel (projective association, re-done in every round from
/// that round's render). A pair keeps the model point p and its surface
/// normal n in the link's frame and the measured point q in the world; its
/// row is the distance n·(p − q) along the normal at the state the solver
/// tries. The model's point and normal come from the rendered depth
/// (back-projected through the pixel centre; the normal from the points of
/// the 4 neighbours, on the same link and not across a crease), or from the
/// points buffer when it is rendered (the silhouette modality's, or its own
/// with depth.contours), so the render reads back no normal buffer, and
/// with the region modality no buffer of its own. The tracker gives depth to the full-size rounds only, not to
/// the coarse levels of a start from far (Tracker::level_depth). Measured points more than occlusion_mm in front of the model are
/// occluders (a hand, another object), more than max_distance_mm behind it
/// something else (the background past an edge): neither is a row. No
/// measurement (0) is no row.
///
/// With DepthOptions::contours it also makes a silhouette of the depth
/// image: the ROI's pixels whose measured Z lies in the model's Z range
/// (widened by occlusion_mm in front and max_distance_mm behind), the
/// pixels without a measurement given to the side they touch (a sensor
/// leaves a band at depth edges empty, on both sides of the edge), and pairs
/// its contour with the model's as the silhouette modality does with its
/// segmentation (CorrespondenceFinder): point-on-ray rows beside the
/// silhouette's, which colour clutter does not move.
///
/// It gives no verdict for the lost flag (agreement() is empty): the
/// silhouette's gap and colours judge the frame.
#include <memory>
#include <vector>

#include "core/pose_solver.hpp"
#include "tracker/correspondences.hpp"
#include "tracker/modality.hpp"

namespace lct {

/// One model point paired with one measured point.
struct DepthPair {
  int link = 0;
  Vec3 p_link;   ///< the model's surface point, link frame, m
  Vec3 n_link;   ///< its unit surface normal, link frame
  Vec3 q_world;  ///< the measured point, world, m
};

/// The point-to-plane rows of a set of pairs: pair i gives the row
/// √(w ρ'_i / N) n_worldᵀ (p_world − q_world) (m), N the number of pairs, w
/// the modality's weight, ρ the robust loss on the distance. Its Jacobian in
/// the link's world twist δξ = (δω, δv) is [(q × n)ᵀ  nᵀ]: the normal turns
/// with the link. Each pair also gives the 3 point rows √(w τ ρ'_i / N)
/// (p_world − q_world), τ = DepthOptions::point_weight, ρ'_i the plane
/// row's IRLS weight.
class DepthBlock final : public ResidualBlock {
 public:
  /// Holds a pointer to `pairs`: keep them alive, and unchanged from the
  /// first evaluate() on, while the block is used.
  void set(const std::vector<DepthPair>* pairs, double weight, double point_weight, RobustLoss loss,
           double robust_scale_m);
  int num_rows() const override { return pairs_ ? (point_weight_ > 0.0 ? 4 : 1) * static_cast<int>(pairs_->size()) : 0; }
  double evaluate(const ChainData& data, bool at_iterate) override;
  void linearize(const ChainData& data, LinkSystem& system) override;

 private:
  const std::vector<DepthPair>* pairs_ = nullptr;
  double weight_ = 1.0;
  double point_weight_ = 0.0;
  RobustLoss loss_ = RobustLoss::kNone;
  double scale_m_ = 0.003;
  std::vector<double> irls_weight_;
};

class DepthModality final : public Modality {
 public:
  /// Registered as "depth" (tracker/modality.cpp).
  explicit DepthModality(const ModalityContext& context);

  std::string name() const override { return "depth"; }
  RenderNeeds render_needs() const override;
  void begin_round() override;
  /// Pairs the camera's model pixels with its measured depth; false when
  /// the camera has no depth image or no pair was found.
  bool prepare(const CameraView& view) override;
  /// With DepthOptions::contours: the contour pairs of the depth
  /// silhouette (below).
  void observe(const CameraView& view, ObserveTiming* timing) override;
  void add_residuals(int camera, SolveInput& input) override;
  int observations(int camera) const override {
    return static_cast<int>(pairs_[camera].size() + contours_[camera].size());
  }
  /// With contours: the solved model's silhouette against the last round's
  /// depth silhouette (IoU and unconfirmed gap, as the silhouette modality
  /// does with its segmentation); without: no verdict.
  std::optional<CameraAgreement> agreement(int camera, bool converged, const FinalRender& render_final) override;

  /// The pairs of camera c in the last round (tests, debug output).
  const std::vector<DepthPair>& pairs(int camera) const { return pairs_[camera]; }
  /// Model samples of camera c's last round that met a measured point in front of them.
  int occluded(int camera) const { return occluded_[camera]; }
  /// The depth silhouette's contour pairs of camera c in the last round.
  const std::vector<ContourCorrespondence>& contours(int camera) const { return contours_[camera]; }
  /// The depth silhouette of camera c's last round (CV_8UC1 over its ROI, 255 inside).
  const cv::Mat& silhouette(int camera) const { return cams_[camera].mask; }
  /// The image rectangle silhouette(camera) covers.
  const cv::Rect& silhouette_roi(int camera) const { return cams_[camera].projection.roi; }

 private:
  const Mechanism* mechanism_;
  DepthOptions options_;
  double cos_max_grazing_ = 0.0;
  /// Per camera: the model's projection and the depth silhouette's scratch.
  struct Camera {
    ModelProjection projection;
    cv::Mat ids;  ///< the round's render's ids (a header of it)
    cv::Mat fg, mask, known_fg, known_bg, grown_fg, grown_bg;
    cv::Mat final_ids, final_occluded, final_fg;  ///< agreement()'s scratch
    bool has_mask = false;  ///< observe() made `mask` this round
    double z_min = 0.0, z_max = 0.0;  ///< the model's Z range over its samples, m
    std::vector<SE3> T_cam_link;      ///< prepare()'s link poses in this camera
    std::vector<SE3> T_link_cam;      ///< their inverses
    std::unique_ptr<CorrespondenceFinder> finder;
  };
  std::vector<Camera> cams_;
  std::vector<LinkRole> roles_;
  std::vector<std::vector<ContourCorrespondence>> contours_;  ///< per camera
  std::vector<std::vector<DepthPair>> pairs_;  ///< per camera
  std::vector<int> occluded_;                  ///< per camera
  std::vector<DepthPair> all_;                 ///< every camera's pairs of the round, for the block
  bool block_added_ = false;
  DepthBlock block_;
};

}  // namespace lct
