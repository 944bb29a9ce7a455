#pragma once
/// The silhouette modality, the reference paper's image side: per camera a
/// local-Gaussian level-set segmentation with the projected model as shape
/// prior (eq. 8-9), then pairs of model and segmented contour points, each a
/// point-on-ray row of eq. 7 (sect. 2.4). Its agreement compares the solved
/// model's silhouette with the last segmentation: IoU and unconfirmed gap.
#include <vector>

#include "tracker/modality.hpp"
#include "tracker/tracker_camera.hpp"

namespace lct {

class SilhouetteModality final : public Modality {
 public:
  /// Registered as "silhouette" (tracker/modality.cpp).
  explicit SilhouetteModality(const ModalityContext& context);

  std::string name() const override { return "silhouette"; }
  RenderNeeds render_needs() const override;
  void begin_round() override;
  bool prepare(const CameraView& view) override;
  void observe(const CameraView& view, ObserveTiming* timing) override;
  void add_residuals(int camera, SolveInput& input) override;
  int observations(int camera) const override { return static_cast<int>(corrs_[camera].size()); }
  void image_residuals(const ChainData& data, double* sum_px2, int* count) const override;
  std::optional<CameraAgreement> agreement(int camera, bool converged, const FinalRender& render_final) override;

  /// Debug output (tracker/debug.hpp): camera c's stage, whether it was
  /// segmented in the last round, and the correspondences of the last solve.
  const CameraStage& stage(int camera) const { return stages_[camera]; }
  bool segmented(int camera) const { return prepared_[camera]; }
  const std::vector<ContourCorrespondence>& correspondences(int camera) const { return corrs_[camera]; }

 private:
  const std::vector<PinholeCamera>* cameras_;
  int near_iterations_ = 0;    ///< SegmentationOptions::near_iterations
  int refine_iterations_ = 0;  ///< SegmentationOptions::refine_iterations
  std::vector<CameraStage> stages_;
  std::vector<std::vector<ContourCorrespondence>> corrs_;
  std::vector<bool> prepared_;
};

}  // namespace lct
