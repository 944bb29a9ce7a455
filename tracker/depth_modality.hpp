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
/// tries. The model's Z and normal come from the rendered surface points
/// (the normal from the points of the 4 neighbours, on the same link and
/// not across a crease), so the render reads back no depth or normal
/// buffer. The tracker gives depth to the full-size rounds only, not to
/// the coarse levels of a start from far (Tracker::level_depth). Measured points more than occlusion_mm in front of the model are
/// occluders (a hand, another object), more than max_distance_mm behind it
/// something else (the background past an edge): neither is a row. No
/// measurement (0) is no row.
///
/// It gives no verdict for the lost flag (agreement() is empty): the
/// silhouette's gap and colours judge the frame.
#include <vector>

#include "core/pose_solver.hpp"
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
  /// Nothing is left to do per pixel after prepare().
  void observe(const CameraView& /*view*/, ObserveTiming* /*timing*/) override {}
  void add_residuals(int camera, SolveInput& input) override;
  int observations(int camera) const override { return static_cast<int>(pairs_[camera].size()); }
  std::optional<CameraAgreement> agreement(int /*camera*/, bool /*converged*/, const FinalRender& /*render*/) override {
    return std::nullopt;
  }

  /// The pairs of camera c in the last round (tests, debug output).
  const std::vector<DepthPair>& pairs(int camera) const { return pairs_[camera]; }
  /// Model samples of camera c's last round that met a measured point in front of them.
  int occluded(int camera) const { return occluded_[camera]; }

 private:
  const Mechanism* mechanism_;
  DepthOptions options_;
  double cos_max_grazing_ = 0.0;
  std::vector<std::vector<DepthPair>> pairs_;  ///< per camera
  std::vector<int> occluded_;                  ///< per camera
  std::vector<DepthPair> all_;                 ///< every camera's pairs of the round, for the block
  bool block_added_ = false;
  DepthBlock block_;
};

}  // namespace lct
