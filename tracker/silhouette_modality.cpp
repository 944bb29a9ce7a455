#include "tracker/silhouette_modality.hpp"

#include <chrono>

#include "core/stopwatch.hpp"

namespace lct {

SilhouetteModality::SilhouetteModality(const ModalityContext& context)
    : cameras_(context.cameras),
      near_iterations_(context.options->segmentation.near_iterations),
      refine_iterations_(context.options->segmentation.refine_iterations) {
  std::vector<LinkRole> roles(context.mechanism->num_links());
  for (int k = 0; k < context.mechanism->num_links(); ++k) roles[k] = context.mechanism->links[k].role;
  for (std::size_t c = 0; c < cameras_->size(); ++c)
    stages_.emplace_back(context.options->segmentation, context.options->correspondences, roles);
  corrs_.resize(cameras_->size());
  prepared_.assign(cameras_->size(), false);
}

RenderNeeds SilhouetteModality::render_needs() const {
  RenderNeeds n;
  n.ids = true;
  n.points = true;
  n.tracked_ids = true;
  return n;
}

void SilhouetteModality::begin_round() {
  for (std::size_t c = 0; c < corrs_.size(); ++c) {
    corrs_[c].clear();
    prepared_[c] = false;
  }
}

bool SilhouetteModality::prepare(const CameraView& view) {
  prepared_[view.camera] = stages_[view.camera].set_projection(*view.render, *view.tracked);
  return prepared_[view.camera];
}

void SilhouetteModality::observe(const CameraView& view, ObserveTiming* timing) {
  CameraStage& stage = stages_[view.camera];
  auto t = std::chrono::steady_clock::now();
  // 0 (or a start from far): SegmentationOptions::iterations.
  const int near_steps = view.round == 0 ? near_iterations_ : refine_iterations_;
  stage.segment(*view.image, view.near && near_steps > 0 ? near_steps : -1, view.near);
  timing->segment_ms += ms_since(t);
  t = std::chrono::steady_clock::now();
  stage.correspond(*view.pinhole, &corrs_[view.camera]);
  timing->correspond_ms += ms_since(t);
}

void SilhouetteModality::add_residuals(int camera, SolveInput& input) {
  append_to_solver(corrs_[camera], input.point_on_ray);
}

void SilhouetteModality::image_residuals(const ChainData& data, double* sum_px2, int* count) const {
  for (std::size_t c = 0; c < corrs_.size(); ++c) {
    const PinholeCamera& cam = (*cameras_)[c];
    for (const ContourCorrespondence& v : corrs_[c]) {
      const Vec3 pc = cam.to_camera(data.T_world_link[v.link] * v.p_link);
      if (!(pc.z() > 1e-9)) continue;
      *sum_px2 += (cam.project_camera(pc) - v.image_px).squaredNorm();
      ++*count;
    }
  }
}

std::optional<CameraAgreement> SilhouetteModality::agreement(int camera, bool converged,
                                                             const FinalRender& render_final) {
  CameraStage& stage = stages_[camera];
  CameraAgreement a;
  if (!prepared_[camera]) return a;  // the tracker counts an unobserved camera as lost anyway
  if (converged) {
    a.iou = stage.projection_iou();
  } else {
    a.iou = stage.iou_with(render_final(camera, stage.roi()));
  }
  a.gap_px = stage.unconfirmed_gap(converged);
  return a;
}

}  // namespace lct
