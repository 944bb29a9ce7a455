#include "tracker/depth_modality.hpp"

#include <cmath>
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "core/se3.hpp"
#include "core/stopwatch.hpp"
#include "tracker/image_ops.hpp"
#include "tracker/tracker_camera.hpp"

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
  const std::size_t n = context.cameras->size();
  pairs_.resize(n);
  contours_.resize(n);
  occluded_.assign(n, 0);
  cams_.resize(n);
  for (Camera& c : cams_) c.finder = std::make_unique<CorrespondenceFinder>(context.options->correspondences);
  for (const Link& l : mechanism_->links) roles_.push_back(l.role);
}

RenderNeeds DepthModality::render_needs() const {
  // The model's surface points come from the points buffer when another
  // modality has it rendered (the silhouette modality), else from the
  // rendered depth (back-projected through the pixel centre); the normals
  // from the points' neighbours. With the region modality, which renders
  // the depth anyway, the depth rows add no buffer: the points would be
  // three floats a pixel more. The depth silhouette's contour pairs read the
  // points buffer.
  RenderNeeds n;
  n.ids = true;
  n.points_or_depth = true;
  n.points = options_.contours;
  n.tracked_ids = options_.contours;
  return n;
}

void DepthModality::begin_round() {
  for (Camera& c : cams_) c.has_mask = false;
  for (auto& p : pairs_) p.clear();
  for (auto& c : contours_) c.clear();
  all_.clear();
  block_added_ = false;
}

namespace {

/// The surface normal at ROI pixel (x, y) of link id `id`, in the frame of
/// the points `at(u, v)` gives for ROI pixels, from the surface points of
/// its 4 neighbours: the cross product of the forward differences and that
/// of the backward ones, which must agree (not across a crease or an edge
/// of the link). False where they do not or a neighbour is another link or
/// off the ROI.
template <class PointAt>
bool surface_normal(const cv::Mat& ids, int x, int y, int id, PointAt&& at, Vec3* n) {
  if (x < 1 || y < 1 || x + 1 >= ids.cols || y + 1 >= ids.rows) return false;
  if (ids.at<std::uint16_t>(y, x - 1) != id || ids.at<std::uint16_t>(y, x + 1) != id ||
      ids.at<std::uint16_t>(y - 1, x) != id || ids.at<std::uint16_t>(y + 1, x) != id)
    return false;
  const Vec3 c = at(x, y);
  const Vec3 forward = (at(x + 1, y) - c).cross(at(x, y + 1) - c);
  const Vec3 backward = (c - at(x - 1, y)).cross(c - at(x, y - 1));
  const double nf = forward.norm(), nb = backward.norm();
  if (!(nf > 0.0) || !(nb > 0.0) || forward.dot(backward) < 0.995 * nf * nb) return false;
  *n = (forward / nf + backward / nb).normalized();
  return true;
}

}  // namespace

bool DepthModality::prepare(const CameraView& view) {
  std::vector<DepthPair>& out = pairs_[view.camera];
  out.clear();
  contours_[view.camera].clear();
  occluded_[view.camera] = 0;
  Camera& state = cams_[view.camera];
  state.z_min = std::numeric_limits<double>::infinity();
  state.z_max = 0.0;
  if (!view.depth || view.depth->empty() || !view.T_world_link || options_.weight == 0.0) return false;
  const render::RenderOutput& r = *view.render;
  const bool from_points = !r.points.empty();
  if (r.ids.empty() || (!from_points && r.depth.empty())) return false;
  const cv::Mat& measured = *view.depth;
  const PinholeCamera& cam = *view.pinhole;
  const Mat3 K_inv = cam.K.inverse();
  const SE3 T_world_cam = cam.T_cam_world.inverse();
  const std::vector<SE3>& T_world_link = *view.T_world_link;
  const int num_links = mechanism_->num_links();
  // Each link's pose in the camera once, not per sampled pixel.
  state.T_cam_link.resize(T_world_link.size());
  state.T_link_cam.resize(T_world_link.size());
  for (std::size_t k = 0; k < T_world_link.size(); ++k) {
    state.T_cam_link[k] = cam.T_cam_world * T_world_link[k];
    state.T_link_cam[k] = state.T_cam_link[k].inverse();
  }
  const double occlusion_m = options_.occlusion_mm * 1e-3, behind_m = options_.max_distance_mm * 1e-3;
  const int stride = options_.stride_px;
  // The rendered surface point of ROI pixel (x, y): in its link's frame
  // from the points buffer, in the camera's from the depth.
  const auto point_at = [&r, &K_inv, from_points](int x, int y) {
    if (from_points) {
      const cv::Vec3f& q = r.points.at<cv::Vec3f>(y, x);
      return Vec3(q[0], q[1], q[2]);
    }
    const double z = r.depth.at<float>(y, x);
    return Vec3(z * (K_inv * Vec3(r.roi.x + x, r.roi.y + y, 1.0)));
  };
  // Cell centres, so that the grid does not favour the ROI's top-left edge.
  for (int y = stride / 2; y < r.roi.height; y += stride) {
    const auto* ids = r.ids.ptr<std::uint16_t>(y);
    const int v = r.roi.y + y;
    if (v < 0 || v >= measured.rows) continue;
    const float* z_meas_row = measured.ptr<float>(v);
    for (int x = stride / 2; x < r.roi.width; x += stride) {
      const int id = ids[x];
      if (id == 0 || id > num_links || roles_[id - 1] != LinkRole::kTracked) continue;
      const int u = r.roi.x + x;
      if (u < 0 || u >= measured.cols) continue;
      const int link = id - 1;
      const SE3& T_cam_link = state.T_cam_link[link];
      const Vec3 rendered = point_at(x, y);
      const Vec3 p_link = from_points ? rendered : state.T_link_cam[link] * rendered;
      const double z = from_points ? (T_cam_link * p_link).z() : rendered.z();
      if (!(z > 0.0)) continue;
      // The model's depth range, for the depth silhouette: every sample.
      state.z_min = std::min(state.z_min, z);
      state.z_max = std::max(state.z_max, z);
      const double zm = z_meas_row[u];
      if (!(zm > 0.0)) continue;
      if (zm < z - occlusion_m) {
        ++occluded_[view.camera];
        continue;
      }
      if (zm > z + behind_m) continue;
      Vec3 n;
      if (!surface_normal(r.ids, x, y, id, point_at, &n)) continue;
      Vec3 n_link = from_points ? n : T_cam_link.linear().transpose() * n;
      // Facing the camera, and not seen too obliquely.
      const Vec3 ray = K_inv * Vec3(u, v, 1.0);
      Vec3 n_cam = T_cam_link.linear() * n_link;
      if (n_cam.dot(ray) > 0.0) n_link = -n_link, n_cam = -n_cam;
      if (!(-n_cam.dot(ray) >= cos_max_grazing_ * ray.norm())) continue;
      DepthPair p;
      p.link = link;
      p.p_link = p_link;
      p.n_link = n_link;
      p.q_world = T_world_cam * (zm * ray);
      if (!p.p_link.allFinite() || !p.n_link.allFinite() || !p.q_world.allFinite()) continue;
      out.push_back(p);
    }
  }
  if (out.empty()) return false;
  if (options_.contours) {
    static const cv::Mat kNone;
    const cv::Mat& tracked = view.tracked ? view.tracked->ids : kNone;
    split_link_ids(r.ids, tracked.empty() || tracked.size() != r.ids.size() ? kNone : tracked, roles_,
                   state.projection.link_id, state.projection.occluded, state.fg);
    state.projection.roi = r.roi;
    state.projection.points = r.points;
    state.ids = r.ids;
  }
  return true;
}

void DepthModality::observe(const CameraView& view, ObserveTiming* timing) {
  if (!options_.contours) return;
  const auto t0 = std::chrono::steady_clock::now();
  Camera& s = cams_[view.camera];
  s.has_mask = false;
  const cv::Rect& roi = s.projection.roi;
  const cv::Rect image(0, 0, view.depth->cols, view.depth->rows);
  if ((roi & image) != roi) return;
  const cv::Mat measured = (*view.depth)(roi);
  const float lo = static_cast<float>(s.z_min - options_.occlusion_mm * 1e-3);
  const float hi = static_cast<float>(s.z_max + options_.max_distance_mm * 1e-3);
  s.known_fg.create(roi.size(), CV_8UC1);
  s.known_bg.create(roi.size(), CV_8UC1);
  for (int y = 0; y < roi.height; ++y) {
    const float* z = measured.ptr<float>(y);
    std::uint8_t* f = s.known_fg.ptr<std::uint8_t>(y);
    std::uint8_t* b = s.known_bg.ptr<std::uint8_t>(y);
    for (int x = 0; x < roi.width; ++x) {
      const bool valid = z[x] > 0.0f;
      f[x] = valid && z[x] >= lo && z[x] <= hi ? 255 : 0;
      b[x] = valid && !(z[x] >= lo && z[x] <= hi) ? 255 : 0;
    }
  }
  // The pixels without a measurement take the side they touch alone: a
  // band straddling a depth edge splits at the edge. Two passes cover a
  // band of two pixels on each side.
  for (int pass = 0; pass < 2; ++pass) {
    cv::dilate(s.known_fg, s.grown_fg, cv::Mat());
    cv::dilate(s.known_bg, s.grown_bg, cv::Mat());
    for (int y = 0; y < roi.height; ++y) {
      std::uint8_t* f = s.known_fg.ptr<std::uint8_t>(y);
      std::uint8_t* b = s.known_bg.ptr<std::uint8_t>(y);
      const std::uint8_t* gf = s.grown_fg.ptr<std::uint8_t>(y);
      const std::uint8_t* gb = s.grown_bg.ptr<std::uint8_t>(y);
      for (int x = 0; x < roi.width; ++x) {
        if (f[x] || b[x]) continue;
        if (gf[x] && !gb[x]) f[x] = 255;
        else if (gb[x] && !gf[x]) b[x] = 255;
      }
    }
  }
  // As the model has it, so that it pulls neither way: what is still
  // unknown (between both sides, or far from either), and the model's
  // links that are not tracked (a static occluder is at the model's depth
  // too, but it is not the tracked links' silhouette).
  s.mask.create(roi.size(), CV_8UC1);
  for (int y = 0; y < roi.height; ++y) {
    const std::uint8_t* f = s.known_fg.ptr<std::uint8_t>(y);
    const std::uint8_t* b = s.known_bg.ptr<std::uint8_t>(y);
    const std::uint8_t* model = s.fg.ptr<std::uint8_t>(y);
    const std::uint16_t* ids = s.ids.ptr<std::uint16_t>(y);
    std::uint8_t* m = s.mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < roi.width; ++x) {
      const bool untracked = ids[x] != 0 && !model[x];
      m[x] = untracked ? model[x] : f[x] ? 255 : b[x] ? 0 : model[x];
    }
  }
  timing->segment_ms += ms_since(t0);
  const auto t1 = std::chrono::steady_clock::now();
  s.has_mask = true;
  s.finder->find(s.projection, s.mask, *view.pinhole, &contours_[view.camera]);
  timing->correspond_ms += ms_since(t1);
}

std::optional<CameraAgreement> DepthModality::agreement(int camera, bool converged, const FinalRender& render_final) {
  Camera& s = cams_[camera];
  if (!options_.contours || !s.has_mask || pairs_[camera].empty()) return std::nullopt;
  const cv::Mat* model = &s.fg;
  if (!converged) {
    const render::RenderOutput& r = render_final(camera, s.projection.roi);
    split_link_ids(r.ids, cv::Mat(), roles_, s.final_ids, s.final_occluded, s.final_fg);
    model = &s.final_fg;
  }
  CameraAgreement a;
  a.iou = silhouette_iou(*model, s.mask);
  a.gap_px = unconfirmed_gap_px(*model, s.mask);
  return a;
}

void DepthModality::add_residuals(int camera, SolveInput& input) {
  append_to_solver(contours_[camera], input.point_on_ray);
  all_.insert(all_.end(), pairs_[camera].begin(), pairs_[camera].end());
  if (block_added_) return;
  block_.set(&all_, options_.weight, options_.point_weight, options_.robust, options_.robust_scale_mm * 1e-3);
  input.blocks->push_back(&block_);
  block_added_ = true;
}

}  // namespace lct
