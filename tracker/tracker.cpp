#include "tracker/tracker.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <chrono>
#include <cmath>
#include <fstream>
#include <stdexcept>
#include <thread>

#include <time.h>

#include <opencv2/imgproc.hpp>

#include "core/assembly.hpp"
#include "core/error.hpp"
#include "core/kinematics.hpp"
#include "core/stopwatch.hpp"
#include "core/thread_pool.hpp"
#include "render/link_models.hpp"
#include "render/mesh_simplify.hpp"
#include "scenarios/io_util.hpp"
#include "scenarios/track_extras.hpp"
#include "tracker/debug.hpp"
#include "tracker/depth_modality.hpp"
#include "tracker/image_ops.hpp"
#include "tracker/round_extrapolation.hpp"
#include "tracker/silhouette_modality.hpp"

namespace lct {
namespace {

using Clock = std::chrono::steady_clock;

bool finite_state(const State& s) {
  return s.theta.allFinite() && s.T_world_base.matrix().allFinite();
}

constexpr std::size_t kRoiPointsPerLink = 600;
/// The colours of re-detection are learned on every kColourEvery-th
/// confident frame (one ids render per camera), blended with kColourRate.
constexpr int kColourEvery = 5;
constexpr double kColourRate = 0.2;
/// Re-detection hypotheses are scored on images and renders this many
/// times smaller, with this ROI margin (px of the small image).
constexpr int kCoarseFactor = 4;
constexpr int kCoarseMarginPx = 6;

/// Two tracks of a frame that end within this of each other (px, the
/// largest image displacement of a model point) found the same state.
constexpr double kSameStatePx = 2.0;

/// How far from init.json's driving joints frame 0's search trusts a
/// confident track before one beyond (rad): a quarter turn.
constexpr double kInitTrustRad = 0.5 * M_PI;

/// Levels of the pyramid narrower than this are not made (px).
constexpr int kMinLevelWidthPx = 64;

/// `camera` for its image resized to w × h (pixel centres at integers:
/// u + 0.5 scales with the image).
PinholeCamera scaled_camera(const PinholeCamera& camera, int w, int h) {
  PinholeCamera k = camera;
  const double sx = static_cast<double>(w) / camera.width, sy = static_cast<double>(h) / camera.height;
  k.K(0, 0) *= sx, k.K(0, 1) *= sx, k.K(1, 1) *= sy;
  k.K(0, 2) = (k.K(0, 2) + 0.5) * sx - 0.5;
  k.K(1, 2) = (k.K(1, 2) + 0.5) * sy - 0.5;
  k.width = w, k.height = h;
  return k;
}

}  // namespace

Tracker::Tracker(const Mechanism& mechanism, const std::vector<TriMesh>& link_meshes,
                 const std::vector<PinholeCamera>& cameras, const TrackerOptions& options, const State& init)
    : mechanism_(mechanism),
      cameras_(cameras),
      options_(options),
      renderer_(cameras.empty() ? 1 : cameras[0].width, cameras.empty() ? 1 : cameras[0].height),
      solver_(mechanism),
      hard_solver_(mechanism),
      chain_(make_chain_data(mechanism)),
      current_(init),
      motion_a_(make_chain_data(mechanism)),
      motion_b_(make_chain_data(mechanism)) {
  if (const std::optional<OptionError> e = options_.check())
    throw std::logic_error("Tracker: unvalidated options (parse_tracker_options checks them): tracker." + e->message());
  if (cameras_.empty()) throw std::logic_error("Tracker: expected at least one camera");
  for (const PinholeCamera& c : cameras_)
    if (c.width != cameras_[0].width || c.height != cameras_[0].height)
      throw std::logic_error("Tracker: expected every camera to have the same image size");
  if (static_cast<int>(link_meshes.size()) != mechanism_.num_links())
    throw std::logic_error("Tracker: expected one mesh per link (" + std::to_string(mechanism_.num_links()) +
                           "), got " + std::to_string(link_meshes.size()));
  if (current_.theta.size() != mechanism_.num_joints() || !finite_state(current_))
    throw InputError("tracker: the start state must have " + std::to_string(mechanism_.num_joints()) +
                     " finite joint values and a finite base pose");

  const std::vector<render::LinkModel> models = render::link_models(mechanism_, link_meshes);
  std::vector<LinkRole> roles(mechanism_.num_links());
  roi_points_.resize(mechanism_.num_links());
  for (int k = 0; k < mechanism_.num_links(); ++k) {
    roles[k] = mechanism_.links[k].role;
    if (roles[k] != LinkRole::kTracked) continue;
    const auto& pos = link_meshes[k].positions;
    const std::size_t step = std::max<std::size_t>(1, pos.size() / kRoiPointsPerLink);
    for (std::size_t i = 0; i < pos.size(); i += step) roi_points_[k].push_back(pos[i].cast<double>());
  }
  renderer_.set_links(models);
  {
    // The hypotheses' meshes: clustered to a pixel of their 4x smaller
    // views where the start state is nearest to a camera. A scanned model's
    // tens of thousands of triangles cost more to draw than the few pixels
    // they cover: the mesh-defects piston's 42k triangles become 8k, and
    // re-detection's scoring costs a fifth (BENCHMARKS.md "Re-detection").
    forward_kinematics(mechanism_, current_, chain_);
    double z_min = std::numeric_limits<double>::infinity();
    for (const PinholeCamera& cam : cameras_)
      for (int k = 0; k < mechanism_.num_links(); ++k)
        for (const Vec3& p : roi_points_[k]) {
          const double z = cam.to_camera(chain_.T_world_link[k] * p).z();
          if (z > 1e-6) z_min = std::min(z_min, z);
        }
    double f_coarse = 0.0;  // the longest focal length: the smallest pixel
    for (const PinholeCamera& cam : cameras_) f_coarse = std::max(f_coarse, std::min(cam.K(0, 0), cam.K(1, 1)) / kCoarseFactor);
    const float cell = std::isfinite(z_min) && f_coarse > 0.0 ? static_cast<float>(z_min / f_coarse) : 0.0f;
    std::vector<TriMesh> coarse(link_meshes.size());
    for (std::size_t k = 0; k < link_meshes.size(); ++k) coarse[k] = render::cluster_vertices(link_meshes[k], cell);
    coarse_links_ = render::link_models(mechanism_, coarse);
  }
  for (int k = 0; k < mechanism_.num_links(); ++k) {
    has_occluders_ = has_occluders_ || (roles[k] == LinkRole::kStaticOccluder && !models[k].meshes.empty());
  }
  // The pyramid: level 0 the images as they are, level l 2^l times
  // smaller, with the px options that describe the image's content scaled
  // alike (the local window, the ROI margin); distances such as
  // max_distance_px stay in the level's own pixels, so a coarse level
  // reaches 2^l times as far. Levels below kMinLevelWidthPx are left out.
  int num_levels = 1;
  while (num_levels <= options_.pyramid_levels && (cameras_[0].width >> num_levels) >= kMinLevelWidthPx) ++num_levels;
  levels_.resize(num_levels);
  for (int l = 0; l < num_levels; ++l) {
    Level& level = levels_[l];
    level.options = options_;
    const int f = 1 << l;
    const int w = cameras_[0].width / f, h = cameras_[0].height / f;
    for (const PinholeCamera& c : cameras_) level.cameras.push_back(l == 0 ? c : scaled_camera(c, w, h));
    SegmentationOptions& seg = level.options.segmentation;
    seg.window_px = std::max(std::min(7, seg.window_px), seg.window_px / f) | 1;
    // The ROI holds what the level observes: its margin must cover the
    // correspondences' reach, in the level's pixels.
    level.options.roi_margin_px =
        std::max(options_.roi_margin_px / f, static_cast<int>(std::ceil(options_.correspondences.max_distance_px +
                                                                         options_.segmentation.band_px)));
    for (std::size_t m = 0; m < options_.modalities.size(); ++m) {
      const ModalityContext context{&mechanism_, &level.cameras, &level.options,
                                    l == 0 ? nullptr : levels_[0].modalities[m].get()};
      const std::string& name = options_.modalities[m];
      level.modalities.push_back(make_modality(name, context));
      if (l == 0) needs_ |= level.modalities.back()->render_needs();
    }
  }
  needs_ = needs_.resolved();
  renders_.resize(cameras_.size());
  tracked_renders_.resize(cameras_.size());
  tracked_cache_.resize(cameras_.size());
  tracked_cache_frame_.assign(cameras_.size(), -1);
  gap_history_.assign(cameras_.size(), std::vector<double>(options_.lost_baseline_frames, 0.0));
  gap_count_.assign(cameras_.size(), 0);
  confirmed_gap_px_.assign(cameras_.size(), 0.0);
  gap_next_.assign(cameras_.size(), 0);
  gap_scratch_.reserve(options_.lost_baseline_frames);
  colours_.assign(cameras_.size(), ColourModel());
  contrast_history_.assign(cameras_.size(), std::vector<double>(options_.lost_baseline_frames, 0.0));
  const int workers = std::min(options_.threads, static_cast<int>(cameras_.size())) - 1;
  pool_ = std::make_unique<ThreadPool>(std::max(workers, 0));
}

Tracker::~Tracker() = default;

const Modality* Tracker::modality(const std::string& name) const {
  for (const auto& m : levels_[0].modalities)
    if (m->name() == name) return m.get();
  return nullptr;
}

double Tracker::max_motion_px(const std::vector<PinholeCamera>& cameras, const State& a, const State& b) {
  forward_kinematics(mechanism_, a, motion_a_);
  forward_kinematics(mechanism_, b, motion_b_);
  double worst = 0.0;
  for (const PinholeCamera& cam : cameras) {
    for (int k = 0; k < mechanism_.num_links(); ++k) {
      for (const Vec3& p : roi_points_[k]) {
        const Vec3 pa = cam.to_camera(motion_a_.T_world_link[k] * p);
        const Vec3 pb = cam.to_camera(motion_b_.T_world_link[k] * p);
        if (!(pa.z() > 1e-6) || !(pb.z() > 1e-6)) continue;
        worst = std::max(worst, (cam.project_camera(pa) - cam.project_camera(pb)).norm());
      }
    }
  }
  return std::isfinite(worst) ? worst : std::numeric_limits<double>::infinity();
}

cv::Rect Tracker::projected_roi(int camera, const State& state, bool* visible) {
  return projected_roi(cameras_[camera], state, options_.roi_margin_px, visible);
}

cv::Rect Tracker::projected_roi(const PinholeCamera& cam, const State& state, int margin_px, bool* visible) {
  const cv::Size size(cam.width, cam.height);
  forward_kinematics(mechanism_, state, chain_);
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  bool any = false;
  for (int k = 0; k < mechanism_.num_links(); ++k) {
    for (const Vec3& p : roi_points_[k]) {
      const Vec3 pc = cam.to_camera(chain_.T_world_link[k] * p);
      if (!(pc.z() > 1e-6)) {  // behind the camera: the projection is unbounded
        *visible = true;
        return cv::Rect(0, 0, cam.width, cam.height);
      }
      const Eigen::Vector2d uv = cam.project_camera(pc);
      x0 = std::min(x0, uv.x()), y0 = std::min(y0, uv.y()), x1 = std::max(x1, uv.x()), y1 = std::max(y1, uv.y());
      any = true;
    }
  }
  if (!any || !std::isfinite(x0 + y0 + x1 + y1)) {
    *visible = false;
    return {};
  }
  // Clamp before converting so that far-off projections stay in int range.
  const double lim = 4.0 * (cam.width + cam.height);
  auto clampd = [&](double v) { return std::clamp(v, -lim, lim); };
  const cv::Rect bbox(cv::Point(static_cast<int>(std::floor(clampd(x0))), static_cast<int>(std::floor(clampd(y0)))),
                      cv::Point(static_cast<int>(std::ceil(clampd(x1))) + 1, static_cast<int>(std::ceil(clampd(y1))) + 1));
  const cv::Rect roi = expand_roi(bbox, margin_px, size);
  *visible = roi.area() > 0;
  return roi;
}

void Tracker::render_camera(const PinholeCamera& pinhole, int camera, const State& state, const cv::Rect& roi,
                            const RenderNeeds& needs) {
  constexpr int kTrackedCacheMarginPx = 16;
  forward_kinematics(mechanism_, state, chain_);
  render::RenderRequest req;
  req.color = false;
  req.ids = needs.ids;
  req.depth = needs.depth;
  req.points = needs.points;
  req.normals = needs.normals;
  req.tracked_ids_only = false;  // the modalities tell the static occluders from the background
  req.roi = roi;
  renderer_.render(pinhole, chain_.T_world_link, req, renders_[camera]);
  render::RenderOutput& tracked = tracked_renders_[camera];
  tracked.ids.release();
  if (!needs.tracked_ids || !has_occluders_) return;
  render::RenderOutput& cache = tracked_cache_[camera];
  // Frame 0 starts from a rough init.json and moves far: fresh every round there.
  if (frame_ == 0 || fresh_tracked_cache_ || tracked_cache_frame_[camera] != frame_ || (cache.roi & roi) != roi) {
    req.ids = true;
    req.depth = false;
    req.points = false;
    req.normals = false;
    req.draw_untracked_links = false;
    req.roi = expand_roi(roi, kTrackedCacheMarginPx, cv::Size(pinhole.width, pinhole.height));
    renderer_.render(pinhole, chain_.T_world_link, req, cache);
    tracked_cache_frame_[camera] = frame_;
  }
  tracked.roi = roi;
  tracked.ids = cache.ids(roi - cache.roi.tl());
}

double Tracker::residual_px(const State& state) {
  forward_kinematics(mechanism_, state, chain_);
  double sum = 0.0;
  int n = 0;
  for (const auto& m : levels_[0].modalities) m->image_residuals(chain_, &sum, &n);
  return n > 0 ? std::sqrt(sum / n) : 0.0;
}

template <class IndexOf>
std::optional<double> Tracker::baseline_value(const std::vector<double>& history, int count, IndexOf index_of) {
  gap_scratch_.clear();
  for (int i = 0; i < count; ++i)
    if (std::isfinite(history[i])) gap_scratch_.push_back(history[i]);
  if (gap_scratch_.empty()) return std::nullopt;
  const std::size_t k = index_of(gap_scratch_.size());
  std::nth_element(gap_scratch_.begin(), gap_scratch_.begin() + k, gap_scratch_.end());
  return gap_scratch_[k];
}

double Tracker::lost_gap_floor_px(int camera) const {
  // The flag's floor is an angle: a track some degrees off sticks out by a
  // gap that grows with the focal length (the piston swing's frames 5-9 deg
  // off: 0.18-0.3 px at 320x240, 0.43-0.62 px at 640x480), while a good
  // 640x480 track's gap reached 0.35 px (the pantograph-free on a plain
  // background, whose frame 0 from an exact init has a gap of 0: with a
  // floor of 0.2 px there frames 4-7 were flagged, every joint within 0.5
  // deg).
  const PinholeCamera& cam = cameras_[camera];
  return options_.lost_gap_floor_mrad * 1e-3 * 0.5 * (cam.K(0, 0) + cam.K(1, 1));
}

std::optional<double> Tracker::gap_baseline(int camera) {
  if (!(options_.lost_gap_ratio > 0.0)) return std::nullopt;
  std::optional<double> baseline;
  if (gap_count_[camera] >= options_.lost_baseline_min_frames) {
    const double q = options_.lost_baseline_quantile;
    baseline = baseline_value(gap_history_[camera], gap_count_[camera],
                              [q](std::size_t n) { return static_cast<std::size_t>(q * static_cast<double>(n - 1)); });
  }
  // A start that never fitted (start_unfit_, set after frame 0) leaves no
  // good frame to set a baseline: until one is set, it is 0, so the frames
  // after it are judged by the floor. lost_gap_px let such a track keep
  // gaps of up to 0.8 px, 6-100 deg off on the piston (its base 2 cm off:
  // frames 1-47 at 0.52-0.74 px, none flagged). BENCHMARKS.md "A start
  // that never fits".
  if (!baseline && start_unfit_) return 0.0;
  return baseline;
}

double Tracker::gap_limit(const std::optional<double>& baseline, double floor_px) const {
  if (!baseline) return options_.lost_gap_px;
  return std::min(options_.lost_gap_px, std::max(floor_px, options_.lost_gap_ratio * *baseline));
}

void Tracker::set_assembly(const AssemblySpec& assembly) {
  for (int j : assembly.driving_joints)
    if (j < 0 || j >= mechanism_.num_joints())
      throw std::logic_error("Tracker::set_assembly: driving joint " + std::to_string(j) + " out of range");
  assembly_ = assembly;
  recovery_ = options_.recovery && !assembly.driving_joints.empty();
}

void Tracker::start_from(const InitialState& init) {
  if (frame_ != 0) throw std::logic_error("Tracker::start_from: only before the first frame");
  const int n = mechanism_.num_joints();
  if (init.joints.size() != n || static_cast<int>(init.known.size()) != n)
    throw std::logic_error("Tracker::start_from: expected one value and one flag per joint");
  if (!init.T_world_base.matrix().allFinite() || !init.joints.allFinite())
    throw InputError("the start state must have finite joint values and a finite base pose");
  current_.T_world_base = init.T_world_base;
  current_.theta = init.joints;
  start_known_ = init.known;
  search_at_start_ = false;
  if (init.complete()) return;
  std::vector<char> driving(n, 0);
  for (int j : assembly_.driving_joints) driving[j] = 1;
  for (int j = 0; j < n; ++j) {
    if (init.known[j]) continue;
    const Joint& joint = mechanism_.joints[j];
    // Only the minimal init format leaves joints out: name its field.
    const std::string field = std::string(joint.type == JointType::kRevolute ? "joints_deg." : "joints_mm.") + joint.name;
    if (!driving[j] && assembly_.driving_joints.empty())
      throw InputError(field + ": missing, and the mechanism has no \"assembly\" to give it (expected a value)");
    if (!driving[j]) continue;
    if (options_.init_search == InitSearch::kOff)
      throw InputError(field + ": missing value of a driving joint, and tracker.init_search is \"off\" (give it, or let frame 0 search for it)");
    if (joint.type == JointType::kPrismatic && !(std::isfinite(joint.lower) && std::isfinite(joint.upper)))
      throw InputError(field + ": missing value of a prismatic driving joint without limits to search between (expected a value)");
    search_at_start_ = true;
  }
  if (search_at_start_) return;  // frame 0's search assembles every hypothesis
  // Every driving joint known: the others from the assembly.
  VecX values(static_cast<Eigen::Index>(assembly_.driving_joints.size()));
  for (std::size_t d = 0; d < assembly_.driving_joints.size(); ++d) values[d] = init.joints[assembly_.driving_joints[d]];
  VecX guess = assembly_.initial_guess(values);
  for (int j = 0; j < n; ++j)
    if (init.known[j]) guess[j] = init.joints[j];
  const AssemblyResult a = assemble(mechanism_, init.T_world_base, assembly_.driving_joints, values, guess);
  if (!a.converged) throw InputError("joints_deg / joints_mm: the given joint values do not assemble: " + a.message);
  for (int j = 0; j < n; ++j) current_.theta[j] = init.known[j] ? init.joints[j] : a.state.theta[j];
}

const cv::Mat& Tracker::tracked_mask(const cv::Mat& ids) {
  hyp_mask_.create(ids.size(), CV_8UC1);
  const int num_links = mechanism_.num_links();
  for (int y = 0; y < ids.rows; ++y) {
    const uint16_t* in = ids.ptr<uint16_t>(y);
    uchar* out = hyp_mask_.ptr<uchar>(y);
    for (int x = 0; x < ids.cols; ++x) {
      const int k = static_cast<int>(in[x]) - 1;
      out[x] = (k >= 0 && k < num_links && mechanism_.links[k].role == LinkRole::kTracked) ? 255 : 0;
    }
  }
  return hyp_mask_;
}

const cv::Mat* Tracker::render_tracked_mask(int camera, const State& state, cv::Rect* roi) {
  bool visible = false;
  *roi = projected_roi(camera, state, &visible);
  if (!visible) return nullptr;
  RenderNeeds ids_only;
  ids_only.ids = true;
  render_camera(cameras_[camera], camera, state, *roi, ids_only);
  return &tracked_mask(renders_[camera].ids);
}

double Tracker::silhouette_width_px(const State& state) {
  double widest = 0.0;
  cv::Rect roi;
  for (int c = 0; c < static_cast<int>(cameras_.size()); ++c)
    if (const cv::Mat* mask = render_tracked_mask(c, state, &roi)) widest = std::max(widest, mask_mean_width_px(*mask));
  return widest;
}

int Tracker::coarsest_level(const State& state) {
  const int top = static_cast<int>(levels_.size()) - 1;
  if (top < 1 || !(options_.pyramid_min_width_px > 0.0)) return top;
  const double width = silhouette_width_px(state);
  int l = 0;
  while (l < top && width / static_cast<double>(1 << (l + 1)) >= options_.pyramid_min_width_px) ++l;
  return l;
}

void Tracker::learn_colours(const std::vector<cv::Mat>& images, const State& state) {
  last_confident_ = state;
  has_confident_ = true;
  bool all_ready = true;
  for (const ColourModel& m : colours_) all_ready = all_ready && m.ready();
  if (all_ready && ++confident_frames_ < kColourEvery) return;
  confident_frames_ = 0;
  cv::Rect roi;
  for (int c = 0; c < static_cast<int>(cameras_.size()); ++c) {
    const cv::Mat* tracked = render_tracked_mask(c, state, &roi);
    if (!tracked) continue;
    colours_[c].update(images[c], roi, *tracked, kColourRate);
    for (const auto& m : levels_[0].modalities) m->learn(c, images[c], roi, *tracked);
  }
  if (recovery_) {
    // What a hypothesis on the object scores, at the hypotheses' scale
    // (their 4x smaller views and clustered meshes score lower than the
    // full-size contrast: the return frame of piston-leave-return 1.80
    // against 1.99).
    make_coarse_views(images);
    confident_score_ = hypothesis_score(state);
  }
}

double Tracker::hypothesis_score(const State& state) {
  forward_kinematics(mechanism_, state, chain_);
  render::RenderRequest req;
  req.color = false;
  req.ids = true;
  req.depth = false;
  req.points = false;
  req.normals = false;
  req.tracked_ids_only = false;
  double score = 0.0;
  for (std::size_t c = 0; c < coarse_cameras_.size(); ++c) {
    bool visible = false;
    const cv::Rect roi = projected_roi(coarse_cameras_[c], state, kCoarseMarginPx, &visible);
    if (!visible) {
      score -= 1.0;
      continue;
    }
    req.roi = roi;
    if (!coarse_renderer_) {
      coarse_renderer_ = std::make_unique<render::Renderer>(coarse_cameras_[c].width, coarse_cameras_[c].height);
      coarse_renderer_->set_links(coarse_links_);
    }
    coarse_renderer_->render(coarse_cameras_[c], chain_.T_world_link, req, coarse_render_);
    const cv::Mat& inside = tracked_mask(coarse_render_.ids);
    score += colours_[c].ready() ? colours_[c].score(coarse_images_[c], roi, inside)
                                 : ColourModel::separation(coarse_images_[c], roi, inside);
  }
  return score;
}

void Tracker::make_coarse_views(const std::vector<cv::Mat>& images) {
  const int w = std::max(1, cameras_[0].width / kCoarseFactor), h = std::max(1, cameras_[0].height / kCoarseFactor);
  coarse_cameras_.resize(cameras_.size());
  coarse_images_.resize(cameras_.size());
  for (std::size_t c = 0; c < cameras_.size(); ++c) {
    coarse_cameras_[c] = scaled_camera(cameras_[c], w, h);
    cv::resize(images[c], coarse_images_[c], cv::Size(w, h), 0, 0, cv::INTER_AREA);
  }
}

int Tracker::search_values_per_joint() const {
  // The grid of driving values: n per driving joint, n^k ≈ recovery_hypotheses.
  const int k = std::max<int>(1, static_cast<int>(assembly_.driving_joints.size()));
  return std::max(2, static_cast<int>(std::floor(std::pow(options_.recovery_hypotheses, 1.0 / k) + 1e-9)));
}

double Tracker::search_step(int joint) const {
  const Joint& j = mechanism_.joints[joint];
  const int n = search_values_per_joint();
  if (std::isfinite(j.lower) && std::isfinite(j.upper)) return (j.upper - j.lower) / n;
  if (j.type == JointType::kRevolute) return 2.0 * M_PI / n;
  return std::numeric_limits<double>::infinity();  // not searched: recover() keeps its value
}

Tracker::Attempt Tracker::recover(const std::vector<cv::Mat>& images, Attempt from_prediction, bool try_all,
                                  bool* holds_best) {
  // Frame 0 searches around init.json; later frames around the last
  // confident one (the current state while none was).
  const State& anchor = frame_ == 0 || !has_confident_ ? current_ : last_confident_;
  const int k = static_cast<int>(assembly_.driving_joints.size());
  const int n = search_values_per_joint();
  std::vector<std::vector<double>> values(k);
  for (int d = 0; d < k; ++d) {
    // The grid's step is search_step's, which frame 0's moved-far rule
    // compares with: one place decides how finely a joint is searched.
    const int jd = assembly_.driving_joints[d];
    const Joint& joint = mechanism_.joints[jd];
    const double last = anchor.theta[jd];
    const double step = search_step(jd);
    if (frame_ == 0 && search_at_start_ && start_known_[jd]) {
      values[d].push_back(last);  // given by init.json: only the missing driving joints are searched
    } else if (std::isfinite(joint.lower) && std::isfinite(joint.upper)) {
      for (int i = 0; i < n; ++i) values[d].push_back(joint.lower + step * (i + 0.5));
    } else if (joint.type == JointType::kRevolute) {
      for (int i = 0; i < n; ++i) values[d].push_back(last + step * i);
    } else {
      values[d].push_back(last);
    }
  }
  const SE3 base = options_.solver.fix_base ? current_.T_world_base : anchor.T_world_base;
  struct Hypothesis {
    State state;
    double score;
  };
  std::vector<Hypothesis> hypotheses;
  make_coarse_views(images);
  std::vector<int> index(k, 0);
  VecX driving(k);
  while (true) {
    for (int d = 0; d < k; ++d) driving[d] = values[d][index[d]];
    const AssemblyResult a = assemble(mechanism_, base, assembly_.driving_joints, driving,
                                      assembly_.initial_guess(driving));
    if (a.converged) hypotheses.push_back({a.state, hypothesis_score(a.state)});
    int d = 0;
    while (d < k && ++index[d] == static_cast<int>(values[d].size())) index[d++] = 0;
    if (d == k) break;
  }
  std::sort(hypotheses.begin(), hypotheses.end(),
            [](const Hypothesis& a, const Hypothesis& b) { return a.score > b.score; });
  int candidates = std::min<int>(options_.recovery_candidates, static_cast<int>(hypotheses.size()));
  // After a lost frame, with the colours learned and the base fixed: when
  // even the best hypothesis scores below lost_contrast_ratio times what
  // the last confident state scored the same way (the lost flag's colour
  // rule, at the hypotheses' scale), the object is not where any
  // hypothesis puts it (out of view, covered): no candidate is tracked.
  // A free base's hypotheses keep the last confident base, so there a low
  // score may only say the base moved, which the candidates' coarse-to-fine
  // tracks can follow: they are tracked as before.
  if (frame_ > 0 && options_.solver.fix_base && !hypotheses.empty() && options_.lost_contrast_ratio > 0.0 &&
      confident_score_ > 0.0) {
    bool ready = true;
    for (const ColourModel& m : colours_) ready = ready && m.ready();
    if (ready && hypotheses.front().score < options_.lost_contrast_ratio * confident_score_) candidates = 0;
  }
  // Each candidate is up to half a grid step off in its driving joints, like
  // a rough init: the rounds of frame 0 (they stop once converged),
  // best-scored first, until one is confident.
  const int rounds = options_.outer_iterations + options_.first_frame_extra_iterations;
  TrackTiming spent = from_prediction.result.timing;
  // A confident track from the prediction (frame 0's from init.json, with
  // try_all) is replaced only by a candidate that found another state.
  const bool keep_same = !from_prediction.result.lost;
  const State from_state = from_prediction.result.state;
  Attempt best = std::move(from_prediction);
  bool best_is_last = *holds_best;  // the modalities hold the observations of best's track
  int best_index = -1;
  // Like frame 0, the candidates start far from where they end: the tracked
  // links' render fresh every round.
  struct FreshCache {
    bool& flag;
    explicit FreshCache(bool& f) : flag(f) { flag = true; }
    ~FreshCache() { flag = false; }
  } fresh(fresh_tracked_cache_);
  // On frame 0 with the driving joints given, a confident track within a
  // quarter turn of them beats one farther: a symmetric mechanism's
  // mirrored state fits the silhouettes as well, and only init.json tells
  // them apart.
  const bool trust_init = frame_ == 0 && !search_at_start_;
  const auto tier = [&](const TrackResult& r) {
    if (r.lost) return 0;
    if (!trust_init) return 1;
    for (int j : assembly_.driving_joints) {
      if (mechanism_.joints[j].type != JointType::kRevolute) continue;
      const double d = wrap_angle(r.state.theta[j] - anchor.theta[j]);
      if (std::abs(d) > kInitTrustRad) return 1;
    }
    return 2;
  };
  int tracked = 0;
  for (int i = 0; i < candidates && (try_all || best.result.lost); ++i) {
    Attempt a = attempt(images, hypotheses[i].state, rounds, true, false);
    ++tracked;
    spent += a.result.timing;
    const bool same = keep_same && max_motion_px(cameras_, a.result.state, from_state) <= kSameStatePx;
    const int ta = tier(a.result), tb = tier(best.result);
    best_is_last = !same && (ta > tb || (ta == tb && a.result.confidence > best.result.confidence));
    if (best_is_last) {
      best = std::move(a);
      best_index = i;
    }
  }
  *holds_best = best_is_last;
  best.result.timing = spent;
  best.result.redetected = best_index >= 0 && !best.result.lost;
  best.result.hypotheses = static_cast<int>(hypotheses.size());
  best.result.candidates = tracked;
  return best;
}

double Tracker::contrast_baseline(int camera) {
  if (gap_count_[camera] < options_.lost_baseline_min_frames) return 0.0;
  const std::optional<double> median =
      baseline_value(contrast_history_[camera], gap_count_[camera], [](std::size_t n) { return n / 2; });
  return median ? std::max(*median, 0.0) : 0.0;
}

State Tracker::predict() const {
  if (!options_.constant_velocity || !has_previous_) return current_;
  State p = current_;
  p.theta = 2.0 * current_.theta - previous_.theta;
  if (!options_.solver.fix_base) p.T_world_base = current_.T_world_base * previous_.T_world_base.inverse() * current_.T_world_base;
  // With the constraints off the chains are tracked apart: nothing closes them.
  if (assembly_.driving_joints.empty() || options_.solver.constraint_mode == ConstraintMode::kOff) return p;
  // The other joints follow the driving ones along the closed chains, not
  // at constant velocity: at 64 deg per frame of the piston's crank the
  // rod and piston extrapolated linearly were ~10 px off. Assembled from
  // the current state, on its branch; the linear guess when that fails.
  VecX driving(static_cast<Eigen::Index>(assembly_.driving_joints.size()));
  for (std::size_t d = 0; d < assembly_.driving_joints.size(); ++d) driving[d] = p.theta[assembly_.driving_joints[d]];
  const AssemblyResult a = assemble(mechanism_, p.T_world_base, assembly_.driving_joints, driving, current_.theta);
  if (a.converged) p.theta = a.state.theta;
  return p;
}

Tracker::Rounds Tracker::run_rounds(Level& level, const std::vector<cv::Mat>& images, const State& start, int rounds,
                                    TrackTiming* timing, bool near, bool extrapolate) {
  const int num_cams = static_cast<int>(level.cameras.size());
  auto& modalities = level.modalities;
  Rounds out;
  out.state = start;
  out.last_start = start;
  out.observed.assign(num_cams, 0);
  State& state = out.state;
  const SolverOptions& solve_opts = options_.solver;
  // The tracked-links cache is per frame, start and level: another run on
  // the same frame starts elsewhere.
  std::fill(tracked_cache_frame_.begin(), tracked_cache_frame_.end(), -1);

  // One job per observed camera and round: the observe() of every modality
  // that prepared the camera.
  struct CameraJob {
    CameraView view;
    ObserveTiming timing;
    double worker_cpu_ms = 0.0;
    std::vector<char> prepared;  ///< per modality: prepare() accepted this camera in the round
    bool observed = false;       ///< some modality did
  };
  std::vector<CameraJob> jobs(num_cams);
  for (CameraJob& job : jobs) job.prepared.assign(modalities.size(), 0);
  // The jobs point into `jobs` and at run_job: if anything below throws
  // while some are queued or running, they must end before those go.
  struct WaitOnExit {
    ThreadPool& pool;
    ~WaitOnExit() {
      try {
        pool.wait();
      } catch (...) {  // the first error is already on its way out
      }
    }
  };
  const std::thread::id tracking_thread = std::this_thread::get_id();
  const auto run_job = [&modalities, tracking_thread](CameraJob& job) {
    const bool on_worker = std::this_thread::get_id() != tracking_thread;
    const double cpu0 = on_worker ? thread_cpu_ms() : 0.0;
    for (std::size_t m = 0; m < modalities.size(); ++m)
      if (job.prepared[m]) modalities[m]->observe(job.view, &job.timing);
    job.worker_cpu_ms = on_worker ? thread_cpu_ms() - cpu0 : 0.0;
  };

  const WaitOnExit wait_on_exit{*pool_};
  const std::vector<cv::Mat>* depth = level_depth(level);
  bool usable = true;
  // Extrapolation over the rounds (TrackerOptions::extrapolation_max_ratio):
  // the last solve's step and image motion (0: no step yet).
  double last_motion = 0.0;
  VecX& last_step = round_step_[0];
  VecX& step = round_step_[1];
  // The solved state an extrapolation started from: what the rounds
  // return when the next round cannot check it (no rows, no usable solve).
  bool extrapolated = false;
  for (int it = 0; it < rounds && usable && !out.converged; ++it) {
    rows_.clear();
    blocks_.clear();
    for (const auto& m : modalities) m->begin_round();
    // Render every camera on this (the GL) thread; each camera's job starts
    // as soon as its render is done.
    for (int c = 0; c < num_cams; ++c) {
      CameraJob& job = jobs[c];
      job.observed = false;
      std::fill(job.prepared.begin(), job.prepared.end(), 0);
      job.timing = ObserveTiming{};
      bool visible = false;
      const cv::Rect roi = projected_roi(level.cameras[c], state, level.options.roi_margin_px, &visible);
      if (!visible) continue;
      const auto t = Clock::now();
      render_camera(level.cameras[c], c, state, roi, needs_);
      timing->render_ms += ms_since(t);
      job.view = CameraView{c, &level.cameras[c], &images[c], &renders_[c], &tracked_renders_[c], it, frame_, near};
      if (depth && !(*depth)[c].empty()) job.view.depth = &(*depth)[c];
      job.view.T_world_link = &chain_.T_world_link;  // render_camera's forward kinematics of `state`
      for (std::size_t m = 0; m < modalities.size(); ++m) {
        job.prepared[m] = modalities[m]->prepare(job.view) ? 1 : 0;
        job.observed = job.observed || job.prepared[m];
      }
      if (!job.observed) continue;
      CameraJob* p = &job;
      pool_->submit([p, &run_job] { run_job(*p); });
    }
    pool_->wait();
    for (int c = 0; c < num_cams; ++c) {
      out.observed[c] = jobs[c].observed ? 1 : 0;
      if (!jobs[c].observed) continue;
      timing->segment_ms += jobs[c].timing.segment_ms;
      timing->correspond_ms += jobs[c].timing.correspond_ms;
      timing->worker_cpu_ms += jobs[c].worker_cpu_ms;
    }
    SolveInput input{&rows_, &blocks_};
    blocks_.push_back(&ray_block_);
    for (int c = 0; c < num_cams; ++c)
      for (std::size_t m = 0; m < modalities.size(); ++m)
        if (jobs[c].prepared[m]) modalities[m]->add_residuals(c, input);
    ray_block_.set(mechanism_, &rows_, solve_opts.robust_loss, solve_opts.robust_scale_m);
    int rows = 0;
    for (const ResidualBlock* b : blocks_) rows += b->num_rows();
    out.any_rows = rows > 0;
    if (!out.any_rows) {
      if (extrapolated) state = round_solved_;
      break;
    }
    out.last_start = state;
    const auto t = Clock::now();
    const SolverSummary summary = solver_.solve(solve_opts, blocks_, state);
    out.termination = summary.termination_type;
    usable = summary.usable;
    double motion = 0.0;
    if (usable) {
      out.solver_iterations += summary.iterations;
      if (level.options.convergence_px > 0.0 || extrapolate)
        motion = max_motion_px(level.cameras, out.last_start, state);
      if (level.options.convergence_px > 0.0) out.converged = motion <= level.options.convergence_px;
    }
    if (usable) extrapolated = false;
    if (usable && !out.converged && extrapolate && it + 1 < rounds) {
      round_solved_ = state;
      extrapolated = extrapolate_rounds(out.last_start, motion, last_motion, last_step,
                                        options_.extrapolation_max_ratio, &step, &state);
      std::swap(last_step, step);
      last_motion = motion;
    }
    timing->solve_ms += ms_since(t);
    if (!usable) {
      state = extrapolated ? round_solved_ : out.last_start;
      out.converged = false;
      break;
    }
    out.solved = true;
    ++out.iterations;
  }
  return out;
}

const std::vector<cv::Mat>& Tracker::level_images(Level& level, const std::vector<cv::Mat>& images) {
  if (level.images_frame != frame_) {
    level.images.resize(images.size());
    for (std::size_t c = 0; c < images.size(); ++c)
      cv::resize(images[c], level.images[c], cv::Size(level.cameras[c].width, level.cameras[c].height), 0, 0,
                 cv::INTER_AREA);
    level.images_frame = frame_;
  }
  return level.images;
}

const std::vector<cv::Mat>* Tracker::level_depth(const Level& level) const {
  // Projective association pairs a model pixel with the surface measured at
  // the same pixel: it needs the model near. The coarse levels are for
  // starts from far, where it paired the model with other surfaces: with
  // depth there the 640x480 pantograph-free track ran off at its fast
  // frames (~100) for good, without it base rms 0.65 mm (BENCHMARKS.md "Depth").
  return &level == &levels_[0] ? depth_ : nullptr;
}

Tracker::Attempt Tracker::attempt(const std::vector<cv::Mat>& images, const State& start, int rounds, bool coarse,
                                  bool predicted) {
  const int num_cams = static_cast<int>(cameras_.size());
  Attempt out;
  out.start = start;
  out.rounds = rounds;
  out.coarse = coarse;
  out.predicted = predicted;
  TrackResult& result = out.result;
  result.correspondences.assign(num_cams, 0);
  result.silhouette_iou.assign(num_cams, 0.0);
  result.silhouette_gap_px.assign(num_cams, 0.0);
  result.gap_limit_px.assign(num_cams, 0.0);
  result.colour_contrast.assign(num_cams, std::numeric_limits<double>::quiet_NaN());
  out.over_retry_limit.assign(num_cams, 0);
  // Coarse to fine: each coarser level first moves the start as far as its
  // capture range (max_distance_px of its own, larger, pixels) allows. The
  // levels the model is too thin for at the start are left out
  // (pyramid_min_width_px): their rounds drag it off.
  State from = start;
  if (coarse) {
    const int level_rounds = predicted ? options_.coarse_rounds : options_.pyramid_rounds;
    const auto t = Clock::now();
    const int coarsest = coarsest_level(from);
    result.timing.render_ms += ms_since(t);
    result.coarse_levels = coarsest;
    for (int l = coarsest; l >= 1; --l) {
      const Rounds r = run_rounds(levels_[l], level_images(levels_[l], images), from, level_rounds, &result.timing,
                                  false, false);
      if (r.solved) from = r.state;
      result.iterations += r.iterations;
      result.solver_iterations += r.solver_iterations;
    }
  }
  // Frame 0 starts from init.json and a search from a hypothesis, only
  // roughly right: no round of theirs is a refinement. The rounds after
  // the coarse levels are not extrapolated either (a fast frame's, a
  // retry's): their start was far.
  const Rounds fine = run_rounds(levels_[0], images, from, rounds, &result.timing, predicted,
                                 predicted && !coarse && options_.extrapolation_max_ratio > 0.0);
  State state = fine.state;
  const State& last_start = fine.last_start;
  const bool solved = fine.solved;
  const bool converged = fine.converged;
  const bool any_rows = fine.any_rows;
  const SolverOptions& solve_opts = options_.solver;
  result.termination = fine.termination;
  result.iterations += fine.iterations;
  result.solver_iterations += fine.solver_iterations;
  auto& modalities = levels_[0].modalities;
  for (int c = 0; c < num_cams; ++c)
    for (const auto& m : modalities) result.correspondences[c] += m->observations(c);
  if (!solved) state = current_;  // an unusable frame keeps the previous state

  if (solved && options_.compare_hard) {
    // Both from the same start with the same iteration budget, so the
    // difference is the constraint treatment alone.
    SolverOptions hard_opts = solve_opts;
    hard_opts.constraint_mode = ConstraintMode::kHard;
    hard_opts.max_iterations = std::max(50, solve_opts.max_iterations);
    SolverOptions soft_opts = hard_opts;
    soft_opts.constraint_mode = solve_opts.constraint_mode;
    State hard = last_start;
    State soft = last_start;
    const SolverSummary s = solver_.solve(soft_opts, blocks_, soft);
    const SolverSummary h = hard_solver_.solve(hard_opts, blocks_, hard);
    // NaN (null in track.json, skipped by eval) when either solve failed:
    // no comparison was made.
    double worst = std::numeric_limits<double>::quiet_NaN();
    if (s.usable && h.usable) {
      worst = 0.0;
      for (int j = 0; j < mechanism_.num_joints(); ++j)
        if (mechanism_.joints[j].type == JointType::kRevolute)
          worst = std::max(worst, std::abs(soft.theta[j] - hard.theta[j]) * 180.0 / M_PI);
    }
    result.soft_hard_deg = worst;
  }

  // Agreement of the solved model with each camera's observations (after a
  // converged round the round's own render stands for the solved state, at
  // most convergence_px from it).
  const FinalRender render_final = [this, &state, &result](int c, const cv::Rect& roi) -> const render::RenderOutput& {
    const auto t = Clock::now();
    RenderNeeds ids_only;
    ids_only.ids = true;
    render_camera(cameras_[c], c, state, roi, ids_only);
    result.timing.render_ms += ms_since(t);
    return renders_[c];
  };
  // Confidence: 0 for the failures that leave nothing to judge, else the
  // worst camera's gap against its limit, capped by a low IoU.
  const bool failed = !solved || !any_rows;
  double confidence = failed ? 0.0 : 1.0;
  bool gross = failed;  // lost beyond the gap rule: no velocity from this frame
  for (int c = 0; c < num_cams; ++c) {
    const std::optional<double> baseline = gap_baseline(c);
    result.gap_limit_px[c] = gap_limit(baseline, lost_gap_floor_px(c));
    if (!fine.observed[c]) {
      confidence = 0.0;
      gross = true;
      continue;
    }
    std::optional<CameraAgreement> worst;
    for (const auto& m : modalities) {
      const std::optional<CameraAgreement> a = m->agreement(c, converged, render_final);
      if (!a) continue;
      if (!worst) worst = a;
      worst->iou = std::min(worst->iou, a->iou);
      worst->gap_px = std::max(worst->gap_px, a->gap_px);
    }
    if (!worst) continue;
    result.silhouette_iou[c] = worst->iou;
    result.silhouette_gap_px[c] = worst->gap_px;
    const double retry_limit = gap_limit(baseline, options_.retry_gap_floor_px);
    out.over_retry_limit[c] = worst->gap_px > retry_limit ? 1 : 0;
    out.doubtful = out.doubtful ||
                   worst->gap_px > std::max(retry_limit, options_.retry_confirmed_ratio * confirmed_gap_px_[c]);
    const double ratio = worst->gap_px / std::max(result.gap_limit_px[c], 1e-9);
    double camera_confidence = 1.0 / (1.0 + ratio * ratio);
    // The colours: after agreement() renders_[c] shows the solved state
    // (or the last round's start, within convergence_px of it).
    if (colours_[c].ready() && !renders_[c].ids.empty()) {
      const double contrast = colours_[c].score(images[c], renders_[c].roi, tracked_mask(renders_[c].ids));
      result.colour_contrast[c] = contrast;
      const double baseline = contrast_baseline(c);
      if (baseline > 0.0 && options_.lost_contrast_ratio > 0.0) {
        const double r = std::max(contrast, 0.0) / (options_.lost_contrast_ratio * baseline);
        camera_confidence = std::min(camera_confidence, r * r * r * r / (1.0 + r * r * r * r));
        gross = gross || r < 1.0;  // the object's colours are not where the model is
      }
    }
    if (worst->iou < options_.lost_iou) {
      camera_confidence = std::min(camera_confidence, 0.5 * worst->iou / options_.lost_iou);
      gross = true;
    }
    confidence = std::min(confidence, camera_confidence);
  }
  result.residual_px = solved ? residual_px(state) : 0.0;
  result.confidence = confidence;
  result.lost = !(confidence >= 0.5);
  out.doubtful = out.doubtful || result.lost;
  result.state = state;
  out.gross = gross;
  return out;
}

Tracker::Attempt Tracker::unsolved_attempt() const {
  const std::size_t num_cams = cameras_.size();
  Attempt out;
  out.start = current_;
  out.gross = true;
  out.doubtful = true;
  TrackResult& r = out.result;
  r.state = current_;
  r.correspondences.assign(num_cams, 0);
  r.silhouette_iou.assign(num_cams, 0.0);
  r.silhouette_gap_px.assign(num_cams, 0.0);
  r.gap_limit_px.assign(num_cams, options_.lost_gap_px);
  r.colour_contrast.assign(num_cams, std::numeric_limits<double>::quiet_NaN());
  r.confidence = 0.0;
  r.lost = true;
  return out;
}

TrackResult Tracker::track(const std::vector<cv::Mat>& images, const std::vector<cv::Mat>& depth) {
  const auto t_start = Clock::now();
  const int num_cams = static_cast<int>(cameras_.size());
  if (static_cast<int>(images.size()) != num_cams)
    throw std::logic_error("Tracker::track: expected " + std::to_string(num_cams) + " images, got " +
                           std::to_string(images.size()));
  if (!depth.empty() && static_cast<int>(depth.size()) != num_cams)
    throw std::logic_error("Tracker::track: expected no depth or " + std::to_string(num_cams) + " depth images, got " +
                           std::to_string(depth.size()));
  for (int c = 0; c < static_cast<int>(depth.size()); ++c)
    if (!depth[c].empty() && (depth[c].type() != CV_32FC1 || depth[c].cols != cameras_[c].width ||
                              depth[c].rows != cameras_[c].height))
      throw std::logic_error("Tracker::track: depth image " + std::to_string(c) + " is not CV_32FC1 of the camera's size");
  depth_ = depth.empty() ? nullptr : &depth;
  struct ForgetDepth {
    const std::vector<cv::Mat>*& d;
    ~ForgetDepth() { d = nullptr; }
  } forget_depth{depth_};
  const int rounds = options_.outer_iterations + (frame_ == 0 ? options_.first_frame_extra_iterations : 0);
  // Frame 0 without a driving joint's value has no start to track from:
  // the search's candidates are its only tracks. A frame 0 lost from
  // init.json is tracked again coarse to fine, and then searched.
  // Later frames go coarse to fine from the prediction when it is likely
  // far off (TrackerOptions::coarse_motion_px: the last frame's was), or
  // when the track from the prediction is lost (on frame 1, with no
  // velocity yet, that is how a fast start is caught: coarse to fine on
  // every frame 1 left the 320x240 piston's slow crank 2 deg off).
  const bool predicted = frame_ > 0;
  const State start = predicted ? predict() : current_;
  const bool pyramid = levels_.size() > 1;
  const bool fast = predicted && pyramid && options_.coarse_motion_px > 0.0 && last_surprise_px_ > options_.coarse_motion_px;
  Attempt best = frame_ == 0 && search_at_start_ ? unsolved_attempt() : attempt(images, start, rounds, fast, predicted);
  bool holds_best = true;  // the modalities hold the observations of best's track
  const bool init_lost = frame_ == 0 && !search_at_start_ && best.result.lost;
  // A frame is tracked again when its track is doubtful, a gap above the
  // retry floor (or above the gap a retry confirmed): a retry keeps the
  // more confident track, so a needless one costs only time (the 640x480
  // piston swing retried on gaps of 0.2-0.4 px that the flag's floor of
  // 0.4 px there does not call lost: without those retries its rms went
  // 0.93 -> 1.70 deg, 2 frames 5 deg off).
  const bool retry = pyramid && (init_lost || (frame_ > 0 && best.doubtful && !best.coarse));
  // A camera's confirmation holds for the run of frames whose track from
  // the prediction is above its retry limit, and not past a miss (that
  // track lost here, the frame's kept track lost or re-detected below).
  for (int c = 0; c < num_cams; ++c)
    if (best.result.lost || best.over_retry_limit.empty() || !best.over_retry_limit[c]) confirmed_gap_px_[c] = 0.0;
  bool confirmed = false;
  if (retry) {
    Attempt again = attempt(images, start, rounds, true, predicted);
    TrackTiming both = best.result.timing;
    both += again.result.timing;
    // A retry that is lost itself does not replace a track lost by its gap
    // alone (near the object, the colours where the model is): neither is
    // confident, and the prediction's follows the motion. On the 250-frame
    // 640x480 pantograph-free with depth and extrapolated rounds, a lost
    // coarse-to-fine retry of frame 102 (confidence 0.47, more than the
    // prediction's) ended 7.8 deg off, and 149 of the 250 frames were lost
    // (BENCHMARKS.md "Extrapolation over the rounds").
    holds_best = again.result.confidence > best.result.confidence && !(again.result.lost && !best.gross && frame_ > 0);
    // A retry that found the same track confirms it: its gaps are the
    // model's own there, and the next frames' retries would find the same
    // (the 250-frame 640x480 pantograph-free with depth retried frames
    // 172-178, each ending 0.04-0.19 px from the track it retried, at
    // 310-570 ms each; BENCHMARKS.md "Retries that confirm the track").
    confirmed = frame_ > 0 && options_.retry_confirm_px > 0.0 && !best.result.lost && !again.result.lost &&
                max_motion_px(cameras_, best.result.state, again.result.state) <= options_.retry_confirm_px;
    if (confirmed)
      for (int c = 0; c < num_cams; ++c)
        if (best.over_retry_limit[c])
          confirmed_gap_px_[c] = std::max(confirmed_gap_px_[c], best.result.silhouette_gap_px[c]);
    again.retry = true;
    if (holds_best) best = std::move(again);
    best.result.timing = both;
  }
  // A confident track from init.json that moved a driving joint by more
  // than half the search's grid step was a start from far, not a
  // refinement: init.json was off by more than the search's own resolution,
  // and the track may have stopped short (crank3 from 30 deg off ended 16
  // deg off with a confidence of 0.86: on frame 0 the gap has no baseline
  // yet). From an exact init.json the joints move by a tenth of a degree.
  // Not with the constraints off: the chains are then open, and their
  // joints drift apart whatever init.json was (the pantograph's a0 moved
  // more than 5 deg on frame 0 from an exact init).
  bool init_moved = false;
  if (frame_ == 0 && !search_at_start_ && !init_lost && options_.solver.constraint_mode != ConstraintMode::kOff)
    for (int j : assembly_.driving_joints) {
      const double moved = joint_difference(mechanism_.joints[j], start.theta[j], best.result.state.theta[j]);
      init_moved = init_moved || std::abs(moved) > 0.5 * search_step(j);
    }
  bool search = false;
  if (frame_ == 0) {
    // A lost track from init.json says init.json is far off: the search
    // runs even when the coarse-to-fine track was confident (on frame 0 the
    // gap has no baseline yet, and a state 30 deg off can pass), and every
    // candidate competes with it. So does one that moved far.
    search = search_at_start_ || options_.init_search == InitSearch::kAlways ||
             (options_.init_search == InitSearch::kAuto && (init_lost || init_moved));
    search = search && !assembly_.driving_joints.empty();
  } else {
    search = recovery_ && best.result.lost;
  }
  if (search) {
    const auto t = Clock::now();
    const double cpu0 = thread_cpu_ms(), worker0 = best.result.timing.worker_cpu_ms;
    const bool try_all = frame_ == 0 && (options_.init_search == InitSearch::kAlways || init_lost || init_moved);
    best = recover(images, std::move(best), try_all, &holds_best);
    best.result.timing.recover_ms = ms_since(t);
    best.result.timing.recover_cpu_ms = thread_cpu_ms() - cpu0 + best.result.timing.worker_cpu_ms - worker0;
  }
  if (!holds_best && keep_observations_ && best.rounds > 0) {
    // The modalities show another track of the frame: track the chosen one
    // again, for the debug output.
    TrackTiming spent = best.result.timing;
    Attempt again = attempt(images, best.start, best.rounds, best.coarse, best.predicted);
    spent += again.result.timing;
    again.result.timing = spent;
    again.result.redetected = best.result.redetected;
    again.result.hypotheses = best.result.hypotheses;
    again.result.candidates = best.result.candidates;
    again.retry = best.retry;
    best = std::move(again);
  }
  TrackResult& result = best.result;
  // With the base fixed, frame 0's search sampled the driving joints, the
  // only freedom left: a frame 0 still lost after it, every camera
  // observed, cannot be brought in by the frames after it. A free base can
  // (the pantograph-free at 320x240 from 2 cm / 10 deg off came in by frame
  // 4, at gaps of 0.21-0.33 px: above the 0.2 px floor, which flagged 17 of
  // its 44 frames within 2 deg), and so can a frame 0 that was judged on
  // nothing (a confidence of 0: no solve, no rows, an unobserved camera or
  // an IoU of 0) or whose search assembled no hypothesis.
  if (frame_ == 0)
    start_unfit_ = options_.solver.fix_base && search && result.hypotheses > 0 && result.lost && result.confidence > 0.0;
  result.retried = retry;
  result.retry_kept = best.retry;  // not when a search's candidate replaced it
  result.retry_confirmed = confirmed;
  if (result.lost || result.redetected)
    std::fill(confirmed_gap_px_.begin(), confirmed_gap_px_.end(), 0.0);
  if (!result.lost) {
    for (int c = 0; c < num_cams; ++c) {
      gap_history_[c][gap_next_[c]] = result.silhouette_gap_px[c];
      contrast_history_[c][gap_next_[c]] = result.colour_contrast[c];
      gap_next_[c] = (gap_next_[c] + 1) % options_.lost_baseline_frames;
      gap_count_[c] = std::min(gap_count_[c] + 1, options_.lost_baseline_frames);
    }
    learn_colours(images, result.state);
  }

  previous_ = current_;
  // No velocity from or across a grossly lost frame (nothing solved or
  // observed, or the silhouette mostly missed): its state says nothing of
  // the motion. Nor from a re-detected one: its motion would be measured
  // from the lost frame before it. A frame lost by its gap alone is near
  // the object, and on fast motion its velocity is the best guess of where
  // the object went.
  has_previous_ = frame_ > 0 && !best.gross && !last_gross_ && !result.redetected;
  last_gross_ = best.gross;
  last_surprise_px_ = predicted && best.rounds > 0 ? max_motion_px(cameras_, start, result.state) : 0.0;
  current_ = result.state;
  ++frame_;
  result.timing.total_ms = ms_since(t_start);
  return result;
}

}  // namespace lct

namespace lct {
namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// Creates `dir` and checks that a file can be written there, before any
/// frame is tracked (a bad --out must not cost a whole run).
void check_output_dir(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw InputError("--out: " + dir.string() + ": expected a directory that can be created (" +
                     (ec ? ec.message() : std::string("it is not a directory")) + ")");
  const std::filesystem::path probe = dir / ".lctrack-write-test";
  std::ofstream out(probe);
  if (!out) throw InputError("--out: " + dir.string() + ": expected a writable directory");
  out.close();
  std::filesystem::remove(probe, ec);
}

}  // namespace

TrackerOptions tracker_options_for(const Sequence& sequence, const TrackRunOptions& run) {
  TrackerOptions options = parse_tracker_options(run.overrides, run.overrides_source, "tracker",
                                                 with_profile(sequence.scenario().tracker, run.profile), nullptr,
                                                 UnknownKeys::kReject);
  // The fast profile is the region modality in the silhouette's place:
  // a --modalities with the level set under it would run the paper's image
  // side while track.json says "fast".
  if (run.profile == TrackProfile::kFast &&
      std::find(options.modalities.begin(), options.modalities.end(), "silhouette") != options.modalities.end())
    throw InputError(run.overrides_source + ": tracker.modalities: lists \"silhouette\" under --profile fast, which "
                     "puts \"region\" in its place (drop \"silhouette\", or use --profile paper)");
  // Modality names are known to the tracker's registry, not to the
  // scenario reader: checked here, naming where the list came from.
  const std::vector<std::string> known = registered_modalities();
  for (std::size_t i = 0; i < options.modalities.size(); ++i) {
    if (std::find(known.begin(), known.end(), options.modalities[i]) != known.end()) continue;
    std::string names;
    for (const std::string& n : known) names += (names.empty() ? "" : ", ") + n;
    std::string source = run.overrides.contains("modalities") ? run.overrides_source : sequence.scenario().source.string();
    if (source.empty()) source = "tracker options";
    throw InputError(source + ": tracker.modalities[" + std::to_string(i) + "]: unknown modality \"" +
                     options.modalities[i] + "\" (registered: " + names + ")");
  }
  std::vector<std::string>& m = options.modalities;
  // With depth images, the paper profile's default adds the region lines
  // beside the level set: the depth rows pin the distance along each view,
  // which the lines leave loose; the lines pin the model across the views,
  // where the level set's contour sits up to 0.4 px inside the object's
  // darker-lit edges on clutter and the depth rows (seen face-on) hold
  // little. On the 250-frame pantograph-free at 640x480 the base went from
  // 0.64 to 0.40 mm and the joints from 0.127 to 0.109 deg (RESULTS.md
  // "Depth"). The default list only: a file's list equal to it counts as
  // the default (synth writes every option, so a synthesised sequence's
  // scenario.json lists it); another list, or --modalities, is kept as given.
  if (run.profile == TrackProfile::kPaper && sequence.any_depth() && m == TrackerOptions().modalities &&
      !run.overrides.contains("modalities"))
    m.insert(std::find(m.begin(), m.end(), "depth"), "region");
  // What the sequence provides: depth only with depth images. Asked for on
  // the command line without them, it is an error; listed in a file (the
  // default lists it), it is left out.
  const auto depth = std::find(m.begin(), m.end(), "depth");
  if (depth != m.end() && !sequence.any_depth()) {
    if (run.overrides.contains("modalities"))
      throw InputError(run.overrides_source + ": tracker.modalities: \"depth\" needs depth images, and " +
                       run.sequence.dir.string() + " has none (expected depth0/, ... and calib.yaml depth_scale_mm_0, ...)");
    m.erase(depth);
    if (m.empty())
      throw InputError(sequence.scenario().source.string() + ": tracker.modalities: only \"depth\" is listed, and " +
                       run.sequence.dir.string() + " has no depth images");
  }
  return options;
}

TrackRunSummary track_sequence(const TrackRunOptions& run) {
  Sequence seq(run.sequence);
  const Scenario& scenario = seq.scenario();
  if (run.warning)
    for (const std::string& w : scenario.warnings) run.warning(w);
  const TrackerOptions options = tracker_options_for(seq, run);
  // Every output is checked before the first frame: a bad one must not
  // cost a whole run (and fail with exit 1 at its end). Nothing is created
  // before every check passed.
  if (!run.debug_dir.empty()) check_output_directory(run.debug_dir, "--debug-dir");
  const std::filesystem::path track_json = run.out_dir / "track.json";
  if (std::filesystem::is_directory(track_json))
    throw InputError("--out: " + track_json.string() + ": is a directory (expected the track.json file to write)");
  check_output_dir(run.out_dir);
  if (!run.debug_dir.empty()) std::filesystem::create_directories(run.debug_dir);

  Tracker tracker(scenario.mechanism, scenario.link_meshes, seq.cameras(), options, seq.init_state().state());
  tracker.set_assembly(scenario.assembly);
  try {
    tracker.start_from(seq.init_state());
  } catch (const InputError& e) {
    throw InputError(seq.init_file().string() + ": " + e.what());
  }
  tracker.keep_observations_of_result(!run.debug_dir.empty());
  const auto* silhouette = dynamic_cast<const SilhouetteModality*>(tracker.modality("silhouette"));
  const auto* depth_modality = dynamic_cast<const DepthModality*>(tracker.modality("depth"));
  const auto* region_modality = dynamic_cast<const RegionModality*>(tracker.modality("region"));
  TrackRunSummary summary;
  summary.track = make_state_file(scenario.mechanism);
  summary.track.profile = track_profile_name(run.profile);
  std::vector<double> times, cpu, t_render, t_segment, t_correspond, t_solve, t_undistort;
  double decode_total = 0.0, decode_cpu_total = 0.0;
  SequenceFrame frame;
  std::vector<cv::Mat> undistorted(seq.num_cameras());
  // Depth only for the depth modality (and none when it is not used: not
  // even decoded).
  std::vector<cv::Mat> depth(depth_modality ? seq.num_cameras() : 0);
  if (!depth_modality) seq.set_read_depth(false);
  summary.modalities = options.modalities;
  bool previous_lost = false;
  while (seq.next(&frame)) {
    decode_total += frame.decode_ms;
    decode_cpu_total += frame.decode_cpu_ms;
    const auto t0 = Clock::now();
    const double cpu0 = thread_cpu_ms();
    for (int c = 0; c < seq.num_cameras(); ++c) seq.undistort(c, frame.images[c], &undistorted[c]);
    for (int c = 0; c < static_cast<int>(depth.size()); ++c) seq.depth_to_camera(c, frame.depth[c], &depth[c]);
    const double undistort_ms = ms_since(t0);
    TrackResult r = tracker.track(undistorted, depth);
    r.timing.undistort_ms = undistort_ms;
    const double time_ms = undistort_ms + r.timing.total_ms;
    const double cpu_ms = thread_cpu_ms() - cpu0 + r.timing.worker_cpu_ms;

    StateFrame out = make_state_frame(scenario.mechanism, r.state, frame.index);
    TrackFrameInfo info;
    info.time_ms = time_ms;
    info.iterations = r.iterations;
    info.solver_iterations = r.solver_iterations;
    info.correspondences = std::vector<double>(r.correspondences.begin(), r.correspondences.end());
    info.residual_px = r.residual_px;
    info.silhouette_iou = r.silhouette_iou;
    info.silhouette_gap_px = r.silhouette_gap_px;
    info.gap_limit_px = r.gap_limit_px;
    // Absent until every camera's colours were learned (no NaN in track.json).
    if (std::all_of(r.colour_contrast.begin(), r.colour_contrast.end(), [](double v) { return std::isfinite(v); }))
      info.colour_contrast = r.colour_contrast;
    info.confidence = r.confidence;
    info.redetected = r.redetected;
    info.hypotheses = r.hypotheses;
    info.candidates = r.candidates;
    info.coarse_levels = r.coarse_levels;
    info.retried = r.retried;
    info.retry_kept = r.retry_kept;
    info.retry_confirmed = r.retry_confirmed;
    info.time_recover_ms = r.timing.recover_ms;
    info.cpu_recover_ms = r.timing.recover_cpu_ms;
    info.lost = r.lost;
    info.termination = termination_name(r.termination);
    if (options.compare_hard) info.soft_hard_deg = r.soft_hard_deg;
    info.time_render_ms = r.timing.render_ms;
    info.time_segment_ms = r.timing.segment_ms;
    info.time_correspond_ms = r.timing.correspond_ms;
    info.time_solve_ms = r.timing.solve_ms;
    info.time_undistort_ms = undistort_ms;
    info.cpu_ms = cpu_ms;
    write_track_info(info, &out.extras);
    summary.track.frames.push_back(std::move(out));

    times.push_back(time_ms);
    cpu.push_back(cpu_ms);
    t_render.push_back(r.timing.render_ms);
    t_segment.push_back(r.timing.segment_ms);
    t_correspond.push_back(r.timing.correspond_ms);
    t_solve.push_back(r.timing.solve_ms);
    t_undistort.push_back(undistort_ms);
    summary.lost_frames += r.lost ? 1 : 0;
    summary.recovered += (!r.lost && previous_lost) ? 1 : 0;
    previous_lost = r.lost;
    ++summary.frames;

    if (!run.debug_dir.empty() && silhouette)
      for (int c = 0; c < seq.num_cameras(); ++c)
        write_debug_images(run.debug_dir, frame.index, c, undistorted[c], silhouette->stage(c),
                           silhouette->segmented(c), silhouette->correspondences(c), scenario.mechanism, r.state,
                           seq.cameras()[c]);
    if (!run.debug_dir.empty() && region_modality)
      for (int c = 0; c < seq.num_cameras(); ++c)
        write_region_debug_image(run.debug_dir, frame.index, c, undistorted[c], region_modality->lines(c),
                                 options.region.agree_px, scenario.mechanism, r.state, seq.cameras()[c]);
    if (!run.debug_dir.empty() && depth_modality)
      for (int c = 0; c < static_cast<int>(depth.size()); ++c)
        if (!depth[c].empty())
          write_depth_debug_image(run.debug_dir, frame.index, c, depth[c], depth_modality->pairs(c), scenario.mechanism,
                                  r.state, seq.cameras()[c]);
    if (run.progress) run.progress(summary.frames, seq.num_frames(), time_ms);
  }
  summary.median_time_ms = median(times);
  summary.median_split.render_ms = median(t_render);
  summary.median_split.segment_ms = median(t_segment);
  summary.median_split.correspond_ms = median(t_correspond);
  summary.median_split.solve_ms = median(t_solve);
  summary.median_split.undistort_ms = median(t_undistort);
  summary.median_split.total_ms = summary.median_time_ms;
  summary.median_cpu_ms = median(cpu);
  summary.mean_cpu_ms = cpu.empty() ? 0.0 : std::accumulate(cpu.begin(), cpu.end(), 0.0) / cpu.size();
  summary.decode_ms_per_frame = summary.frames > 0 ? decode_total / summary.frames : 0.0;
  summary.decode_cpu_ms_per_frame = summary.frames > 0 ? decode_cpu_total / summary.frames : 0.0;
  write_state_file(summary.track, run.out_dir / "track.json");
  return summary;
}

}  // namespace lct
