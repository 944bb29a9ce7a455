#include "tracker/depth_modality.hpp"

#include <cmath>
#include <cstdint>

#include "core/se3.hpp"

namespace lct {

void DepthBlock::set(const std::vector<DepthPair>* pairs, double weight, double point_weight, RobustLoss loss,
                     double robust_scale_m) {
  pairs_ = pairs;
  weight_ = weight;
  point_weight_ = point_weight;
  loss_ = loss;
  scale_m_ = robust_scale_m;
}

double DepthBlock::evaluate(const ChainData& data, bool at_iterate) {
  if (!pairs_ || pairs_->empty()) return 0.0;
  const std::vector<DepthPair>& pairs = *pairs_;
  const double w_n = weight_ / static_cast<double>(pairs.size());
  // The pairs may grow after set() (one camera after another): only a
  // count above all previous ones allocates.
  if (irls_weight_.size() < pairs.size()) irls_weight_.resize(pairs.size(), 1.0);
  double total = 0.0;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const DepthPair& d = pairs[i];
    const SE3& T = data.T_world_link[d.link];
    const Vec3 e = T * d.p_link - d.q_world;
    const double r = (T.linear() * d.n_link).dot(e);
    const double s = r * r;
    if (at_iterate) irls_weight_[i] = robust_weight(loss_, s, scale_m_);
    // The point rows take the plane row's IRLS weight (of the last iterate).
    total += w_n * (robust_rho(loss_, s, scale_m_) + point_weight_ * irls_weight_[i] * e.squaredNorm());
  }
  return total;
}

void DepthBlock::linearize(const ChainData& data, LinkSystem& system) {
  if (!pairs_ || pairs_->empty()) return;
  const std::vector<DepthPair>& pairs = *pairs_;
  const double w_n = weight_ / static_cast<double>(pairs.size());
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const DepthPair& d = pairs[i];
    const double s2 = w_n * irls_weight_[i];
    if (s2 == 0.0) continue;
    const SE3& T = data.T_world_link[d.link];
    const Vec3 n = T.linear() * d.n_link;
    const Vec3 p = T * d.p_link;
    const double r = n.dot(p - d.q_world);
    // d r = (δω × n)·(p − q) + n·(δω × p + δv) = δω·(q × n) + n·δv.
    Eigen::Matrix<double, 1, 6> J;
    J.head<3>() = d.q_world.cross(n).transpose();
    J.tail<3>() = n.transpose();
    const double sq = std::sqrt(s2);
    system.add_rows<1>(d.link, sq * J, Eigen::Matrix<double, 1, 1>(sq * r));
    if (point_weight_ > 0.0) {
      // d(p − q) = −p^ δω + δv.
      Eigen::Matrix<double, 3, 6> Jp;
      Jp.leftCols<3>() = -hat(p);
      Jp.rightCols<3>() = Mat3::Identity();
      const double sp = std::sqrt(s2 * point_weight_);
      system.add_rows<3>(d.link, sp * Jp, Vec3(sp * (p - d.q_world)));
    }
  }
}

DepthModality::DepthModality(const ModalityContext& context)
    : mechanism_(context.mechanism), options_(context.options->depth) {
  cos_max_grazing_ = std::cos(options_.max_grazing_deg * M_PI / 180.0);
  pairs_.resize(context.cameras->size());
  occluded_.assign(context.cameras->size(), 0);
}

RenderNeeds DepthModality::render_needs() const {
  RenderNeeds n;
  n.ids = true;
  n.points = true;
  n.depth = true;
  n.normals = true;
  return n;
}

void DepthModality::begin_round() {
  for (auto& p : pairs_) p.clear();
  all_.clear();
  block_added_ = false;
}

bool DepthModality::prepare(const CameraView& view) {
  std::vector<DepthPair>& out = pairs_[view.camera];
  out.clear();
  occluded_[view.camera] = 0;
  if (!view.depth || view.depth->empty() || !view.T_world_link || options_.weight == 0.0) return false;
  const render::RenderOutput& r = *view.render;
  if (r.ids.empty() || r.depth.empty() || r.points.empty() || r.normals.empty()) return false;
  const cv::Mat& measured = *view.depth;
  const PinholeCamera& cam = *view.pinhole;
  const Mat3 K_inv = cam.K.inverse();
  const SE3 T_world_cam = cam.T_cam_world.inverse();
  const Mat3& R_wc = T_world_cam.linear();
  const std::vector<SE3>& T_world_link = *view.T_world_link;
  const int num_links = mechanism_->num_links();
  const double occlusion_m = options_.occlusion_mm * 1e-3, behind_m = options_.max_distance_mm * 1e-3;
  const int stride = options_.stride_px;
  // Cell centres, so that the grid does not favour the ROI's top-left edge.
  for (int y = stride / 2; y < r.roi.height; y += stride) {
    const auto* ids = r.ids.ptr<std::uint16_t>(y);
    const auto* z_model = r.depth.ptr<float>(y);
    const auto* points = r.points.ptr<cv::Vec3f>(y);
    const auto* normals = r.normals.ptr<cv::Vec3f>(y);
    const int v = r.roi.y + y;
    if (v < 0 || v >= measured.rows) continue;
    const float* z_meas_row = measured.ptr<float>(v);
    for (int x = stride / 2; x < r.roi.width; x += stride) {
      const int id = ids[x];
      if (id == 0 || id > num_links || mechanism_->links[id - 1].role != LinkRole::kTracked) continue;
      const int u = r.roi.x + x;
      if (u < 0 || u >= measured.cols) continue;
      const double zm = z_meas_row[u], z = z_model[x];
      if (!(zm > 0.0) || !(z > 0.0)) continue;
      if (zm < z - occlusion_m) {
        ++occluded_[view.camera];
        continue;
      }
      if (zm > z + behind_m) continue;
      const Vec3 ray = K_inv * Vec3(u, v, 1.0);
      const Vec3 n_cam(normals[x][0], normals[x][1], normals[x][2]);
      if (!(std::abs(n_cam.dot(ray)) >= cos_max_grazing_ * ray.norm() * n_cam.norm()) || n_cam.squaredNorm() < 0.25)
        continue;
      DepthPair p;
      p.link = id - 1;
      p.p_link = Vec3(points[x][0], points[x][1], points[x][2]);
      p.n_link = T_world_link[p.link].linear().transpose() * (R_wc * n_cam.normalized());
      p.q_world = T_world_cam * (zm * ray);
      if (!p.p_link.allFinite() || !p.n_link.allFinite() || !p.q_world.allFinite()) continue;
      out.push_back(p);
    }
  }
  return !out.empty();
}

void DepthModality::add_residuals(int camera, SolveInput& input) {
  all_.insert(all_.end(), pairs_[camera].begin(), pairs_[camera].end());
  if (block_added_) return;
  block_.set(&all_, options_.weight, options_.point_weight, options_.robust, options_.robust_scale_mm * 1e-3);
  input.blocks->push_back(&block_);
  block_added_ = true;
}

}  // namespace lct
