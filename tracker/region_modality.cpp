#include "tracker/region_modality.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/error.hpp"
#include "core/stopwatch.hpp"
#include "tracker/image_ops.hpp"
#include "tracker/tracker_camera.hpp"

namespace lct {
namespace {

/// The posterior is a ratio of histogram counts: 0 and 1 occur (a colour
/// seen on one side only). Clamped so that one such pixel costs a bounded
/// log-likelihood, log(1e-3) ≈ −6.9 nats, like the level set's
/// max_log_ratio of 8.
constexpr double kPosteriorFloor = 1e-3;

/// Half-width of the window whose background pixels give a contour
/// sample's outward normal (the mean direction to them), px.
constexpr int kNormalRadius = 2;
/// A sample's normal is kept when its background pixels' mean offset is at
/// least this, px (see sample_contour).
constexpr double kMinMeanOffset = 0.5;

}  // namespace

RegionModality::RegionModality(const ModalityContext& context)
    : cameras_(context.cameras),
      finest_(dynamic_cast<const RegionModality*>(context.finest)),
      options_(context.options->region) {
  std::string why;
  if (!options_.is_valid(&why)) throw InputError("RegionModality: " + why);
  roles_.resize(context.mechanism->num_links());
  for (int k = 0; k < context.mechanism->num_links(); ++k) roles_[k] = context.mechanism->links[k].role;
  cams_.resize(cameras_->size());
}

RenderNeeds RegionModality::render_needs() const {
  RenderNeeds n;
  // Depth gives both the contour samples' surface points (back-projected:
  // the points buffer's three float attachments cost more to draw and read
  // than the few hundred samples need) and where a static occluder hides
  // the model's contour (no second render of the tracked links alone).
  n.ids = true;
  n.depth = true;
  return n;
}

void RegionModality::begin_round() {
  for (Camera& c : cams_) {
    c.lines.clear();
    c.prepared = false;
    c.samples_observed = false;
  }
}

void RegionModality::sample_contour(Camera& cam, const cv::Mat& link_id, const cv::Mat& occluded,
                                    const cv::Mat& fg) const {
  cam.samples.clear();
  model_contour(link_id, occluded, cv::Point(0, 0), &cam.contour);
  const int stride = options_.stride_px;
  cam.cell_used.create((fg.rows + stride - 1) / stride, (fg.cols + stride - 1) / stride, CV_8UC1);
  cam.cell_used.setTo(0);
  for (const cv::Point& p : cam.contour) {
    uchar& used = cam.cell_used.at<uchar>(p.y / stride, p.x / stride);
    if (used) continue;
    double nx = 0.0, ny = 0.0;
    int background = 0;
    for (int dy = -kNormalRadius; dy <= kNormalRadius; ++dy) {
      const int y = p.y + dy;
      if (y < 0 || y >= fg.rows) continue;
      const uchar* row = fg.ptr<uchar>(y);
      for (int dx = -kNormalRadius; dx <= kNormalRadius; ++dx) {
        const int x = p.x + dx;
        if (x < 0 || x >= fg.cols || row[x] != 0) continue;
        nx += dx;
        ny += dy;
        ++background;
      }
    }
    // The background's mean offset: about 1.5 px on a straight edge, near
    // 0 where background lies on both sides (a part a pixel or two wide,
    // whose normal would point along the part). Half a pixel or more.
    const double norm = std::hypot(nx, ny);
    if (!(norm >= kMinMeanOffset * background) || background == 0) continue;
    used = 1;
    cam.samples.push_back({p, cv::Point2d(nx / norm, ny / norm)});
  }
}

std::optional<double> RegionModality::find_step(const cv::Mat& image_bgr, const ColourModel& colours,
                                                const cv::Point2d& start, const cv::Point2d& normal, int line_px,
                                                std::vector<double>* scratch) {
  // Samples t = −(line_px − 1) .. line_px along the normal; t ≤ 0 is the
  // model's inside. A split j puts the first j samples inside.
  const int n = 2 * line_px;
  std::vector<double>& s = *scratch;
  s.resize(2 * static_cast<std::size_t>(n));
  double* log_in = s.data();        // log P(object) of sample k
  double* log_out = s.data() + n;   // log P(background) of sample k
  for (int k = 0; k < n; ++k) {
    const double t = k - (line_px - 1);
    const int x = static_cast<int>(std::lround(start.x + t * normal.x));
    const int y = static_cast<int>(std::lround(start.y + t * normal.y));
    if (x < 0 || y < 0 || x >= image_bgr.cols || y >= image_bgr.rows) return std::nullopt;
    const double p = std::clamp(static_cast<double>(colours.posterior(image_bgr.ptr<uchar>(y) + 3 * x)),
                                kPosteriorFloor, 1.0 - kPosteriorFloor);
    log_in[k] = std::log(p);
    log_out[k] = std::log(1.0 - p);
  }
  // E(j) = Σ_{k<j} log_in + Σ_{k≥j} log_out, by one running sum.
  double e = 0.0;
  for (int k = 0; k < n; ++k) e += log_out[k];
  double best = e, e_prev = 0.0, e_best_prev = 0.0, e_best_next = 0.0;
  int best_j = 0;
  bool need_next = false;
  for (int j = 1; j <= n; ++j) {
    e_prev = e;
    e += log_in[j - 1] - log_out[j - 1];
    if (need_next) {
      e_best_next = e;
      need_next = false;
    }
    if (e > best) {
      best = e;
      best_j = j;
      e_best_prev = e_prev;
      need_next = true;
    }
  }
  if (best_j == 0 || best_j == n) return std::nullopt;
  // Sub-pixel: the vertex of the parabola through the best split and its neighbours.
  double frac = 0.0;
  const double curvature = e_best_prev - 2.0 * best + e_best_next;
  if (curvature < 0.0) frac = std::clamp(0.5 * (e_best_prev - e_best_next) / curvature, -0.5, 0.5);
  // Split j = line_px is the model's own contour (samples t ≤ 0 inside).
  return static_cast<double>(best_j - line_px) + frac;
}

void RegionModality::mark_occlusion_edges(Camera& cam, const cv::Mat& ids, const cv::Mat& depth) const {
  // A pixel of another link that touches the model's silhouette and lies
  // in front of it there: the contour pixel beside it is where that link
  // hides the model, not the model's own edge (model_contour skips it).
  cam.occluded.create(ids.size(), CV_8UC1);
  cam.occluded.setTo(0);
  const int w = ids.cols, h = ids.rows;
  for (int y = 0; y < h; ++y) {
    const uint16_t* id = ids.ptr<uint16_t>(y);
    const uchar* fg = cam.fg.ptr<uchar>(y);
    const float* z = depth.ptr<float>(y);
    uchar* occ = cam.occluded.ptr<uchar>(y);
    for (int x = 0; x < w; ++x) {
      if (id[x] == 0 || fg[x] != 0) continue;
      const auto in_front_of = [&](int xx, int yy) {
        return cam.fg.at<uchar>(yy, xx) != 0 && z[x] < depth.at<float>(yy, xx);
      };
      if ((x > 0 && in_front_of(x - 1, y)) || (x + 1 < w && in_front_of(x + 1, y)) ||
          (y > 0 && in_front_of(x, y - 1)) || (y + 1 < h && in_front_of(x, y + 1)))
        occ[x] = 255;
    }
  }
}

bool RegionModality::line_in_image(const cv::Size& size, const cv::Point2d& start, const cv::Point2d& normal,
                                   int line_px) {
  // The samples lie on a segment and the image is convex: its two ends decide.
  for (const double t : {static_cast<double>(-(line_px - 1)), static_cast<double>(line_px)}) {
    const long x = std::lround(start.x + t * normal.x), y = std::lround(start.y + t * normal.y);
    if (x < 0 || y < 0 || x >= size.width || y >= size.height) return false;
  }
  return true;
}

bool RegionModality::prepare(const CameraView& view) {
  Camera& cam = cams_[view.camera];
  const render::RenderOutput& r = *view.render;
  split_link_ids(r.ids, cv::Mat(), roles_, cam.link_id, cam.occluded, cam.fg);
  mark_occlusion_edges(cam, r.ids, r.depth);
  cam.roi = r.roi;
  cam.depth = r.depth;
  cam.T_link_world.resize(view.T_world_link->size());
  for (std::size_t k = 0; k < cam.T_link_world.size(); ++k) cam.T_link_world[k] = (*view.T_world_link)[k].inverse();
  cam.image = view.image;
  const bool visible = cv::countNonZero(cam.fg) > 0;
  // Frame 0's start state is the one the user gave: learn its colours
  // (the full-size level only; a coarse level reads those).
  if (!finest_ && !cam.colours.ready() && visible) {
    cam.colours.update(*view.image, cam.roi, cam.fg, 1.0);
    cam.provisional = true;
  }
  cam.prepared = colours(view.camera).ready() && visible;
  return cam.prepared;
}

void RegionModality::observe(const CameraView& view, ObserveTiming* timing) {
  Camera& cam = cams_[view.camera];
  const auto t0 = std::chrono::steady_clock::now();
  sample_contour(cam, cam.link_id, cam.occluded, cam.fg);
  cam.steps.assign(cam.samples.size(), Camera::Step());
  cam.lines.clear();
  const PinholeCamera& pinhole = *view.pinhole;  // this level's
  const Mat3 K_inv = pinhole.K.inverse();
  const SE3 T_world_cam = pinhole.T_cam_world.inverse();
  for (std::size_t i = 0; i < cam.samples.size(); ++i) {
    const Sample& s = cam.samples[i];
    const float z = cam.depth.at<float>(s.px);
    if (!(z > 0.0f) || !std::isfinite(z)) continue;
    const cv::Point2d start(s.px.x + cam.roi.x, s.px.y + cam.roi.y);
    const int link = static_cast<int>(cam.link_id.at<uint16_t>(s.px)) - 1;
    // The surface point at the pixel's centre, as the points buffer has it.
    const Vec3 p_cam = static_cast<double>(z) * (K_inv * Vec3(start.x, start.y, 1.0));
    const std::optional<double> step =
        find_step(*view.image, colours(view.camera), start, s.normal, options_.line_px, &cam.scratch);
    cam.steps[i] = Camera::Step{true, step};
    if (!step) continue;
    const double w = robust_weight(options_.robust, *step * *step, options_.robust_scale_px);
    if (w <= 0.0) continue;
    Line l;
    l.link = link;
    l.p_link = cam.T_link_world[link] * (T_world_cam * p_cam);
    l.model_px = Eigen::Vector2d(start.x, start.y);
    l.image_px = Eigen::Vector2d(start.x + *step * s.normal.x, start.y + *step * s.normal.y);
    l.offset_px = *step;
    l.ray_world = pinhole.ray_world(l.image_px);
    l.weight = w;
    cam.lines.push_back(l);
  }
  // prepare() took this view's image and this level's colours: what
  // agreement() searches with (it gives no verdict on a coarse level).
  cam.samples_observed = true;
  timing->correspond_ms += ms_since(t0);
}

void RegionModality::add_residuals(int camera, SolveInput& input) {
  const Camera& cam = cams_[camera];
  input.point_on_ray->reserve(input.point_on_ray->size() + cam.lines.size());
  for (const Line& l : cam.lines) {
    Correspondence c;
    c.link = l.link;
    c.p_link = l.p_link;
    c.ray_world = l.ray_world;
    c.weight = l.weight;
    input.point_on_ray->push_back(c);
  }
}

void RegionModality::image_residuals(const ChainData& data, double* sum_px2, int* count) const {
  for (std::size_t c = 0; c < cams_.size(); ++c) {
    const PinholeCamera& pinhole = (*cameras_)[c];
    for (const Line& l : cams_[c].lines) {
      const Vec3 pc = pinhole.to_camera(data.T_world_link[l.link] * l.p_link);
      if (!(pc.z() > 1e-9)) continue;
      *sum_px2 += (pinhole.project_camera(pc) - l.image_px).squaredNorm();
      ++*count;
    }
  }
}

std::optional<CameraAgreement> RegionModality::agreement(int camera, bool converged, const FinalRender& render_final) {
  Camera& cam = cams_[camera];
  CameraAgreement a;
  if (!cam.prepared || cam.image == nullptr || finest_) return a;  // the tracker counts an unobserved camera as lost anyway
  const PinholeCamera& full = (*cameras_)[camera];
  if (cam.image->cols != full.width || cam.image->rows != full.height) return a;  // the last round was not at full size
  // The lines of the solved state: the last round's when the solve left the
  // model where that round's render has it (and their steps, which
  // observe() searched at that state), else those of a render there.
  const cv::Mat* link_id = &cam.link_id;
  const cv::Mat* occluded = &cam.occluded;
  const cv::Mat* fg = &cam.fg;
  const bool reuse = converged && cam.samples_observed;
  if (!converged) {
    const render::RenderOutput& r = render_final(camera, cam.roi);
    split_link_ids(r.ids, cv::Mat(), roles_, cam.final_link_id, cam.final_occluded, cam.final_fg);
    link_id = &cam.final_link_id;
    // The round's occluder edges (the final render has no depth): the
    // occluder is static and the model moved by the last solve's step
    // only, so a contour pixel that came to lie beside it is judged; only
    // the verdict sees it, not the rows.
    occluded = &cam.occluded;
    fg = &cam.final_fg;
  }
  if (!reuse) {
    sample_contour(cam, *link_id, *occluded, *fg);
    cam.samples_observed = false;
  }
  int agree = 0, stepped = 0, counted = 0;
  double gap = 0.0;
  for (std::size_t i = 0; i < cam.samples.size(); ++i) {
    const Sample& s = cam.samples[i];
    const cv::Point2d start(s.px.x + cam.roi.x, s.px.y + cam.roi.y);
    if (!line_in_image(cam.image->size(), start, s.normal, options_.line_px)) continue;  // no verdict at the border
    ++counted;
    const std::optional<double> step =
        reuse && cam.steps[i].looked ? cam.steps[i].offset_px
                                     : find_step(*cam.image, cam.colours, start, s.normal, options_.line_px, &cam.scratch);
    if (!step) continue;
    ++stepped;
    if (std::abs(*step) <= options_.agree_px) ++agree;
    // Inside the model by more than a line that agrees: what the model
    // claims and the colours do not confirm.
    gap += std::max(0.0, -*step - options_.agree_px);
  }
  if (counted == 0) return a;
  a.iou = static_cast<double>(agree) / static_cast<double>(counted);
  a.gap_px = stepped > 0 ? gap / stepped : 0.0;
  return a;
}

void RegionModality::learn(int camera, const cv::Mat& image, const cv::Rect& roi, const cv::Mat& tracked) {
  if (finest_) return;  // a coarse level reads the full-size level's
  Camera& cam = cams_[camera];
  if (!cam.colours.ready()) return;
  // The start state is a guess (a crank a few degrees off): the first kept
  // frame's colours replace what it gave.
  cam.colours.update(image, roi, tracked, cam.provisional ? 1.0 : options_.learning_rate);
  cam.provisional = false;
}

}  // namespace lct
