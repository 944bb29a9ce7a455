#include "tracker/tracker.hpp"

#include <algorithm>
#include <limits>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <sstream>
#include <thread>

#include <time.h>

#include "core/error.hpp"
#include "core/kinematics.hpp"
#include "render/link_models.hpp"
#include "tracker/debug.hpp"

namespace lct {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

bool finite_state(const State& s) {
  return s.theta.allFinite() && s.T_world_base.matrix().allFinite();
}

constexpr std::size_t kRoiPointsPerLink = 600;

/// CPU time of the calling thread, ms (excludes time the thread waits for a
/// core: on a loaded machine this is the work, the wall clock is not).
double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

/// A fixed set of worker threads running per-camera jobs (camera indices,
/// so submitting allocates nothing once the queue has grown to the camera
/// count). finish() lets the calling thread take queued jobs too, then waits
/// for the running ones; the first exception of a job is rethrown there.
class Tracker::Workers {
 public:
  Workers(Tracker* owner, int threads, int max_jobs) : owner_(owner) {
    queue_.reserve(static_cast<std::size_t>(max_jobs));
    for (int i = 0; i < threads; ++i) threads_.emplace_back([this] { loop(); });
  }
  ~Workers() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    for (std::thread& t : threads_) t.join();
  }
  void submit(int job) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      queue_.push_back(job);
      ++pending_;
    }
    wake_.notify_one();
  }
  void finish() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (next_ < queue_.size()) {
      const int job = queue_[next_++];
      lock.unlock();
      run(job, false);
      lock.lock();
    }
    done_.wait(lock, [this] { return pending_ == 0; });
    queue_.clear();
    next_ = 0;
    if (error_) {
      std::exception_ptr e = error_;
      error_ = nullptr;
      std::rethrow_exception(e);
    }
  }

 private:
  void loop() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      wake_.wait(lock, [this] { return stop_ || next_ < queue_.size(); });
      if (stop_) return;
      const int job = queue_[next_++];
      lock.unlock();
      run(job, true);
      lock.lock();
    }
  }
  void run(int job, bool on_worker) {
    std::exception_ptr error;
    try {
      owner_->image_side(job, on_worker);
    } catch (...) {
      error = std::current_exception();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (error && !error_) error_ = error;
    if (--pending_ == 0) done_.notify_all();
  }

  Tracker* owner_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::vector<int> queue_;
  std::size_t next_ = 0;
  int pending_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
  std::vector<std::thread> threads_;
};

bool TrackerOptions::is_valid(std::string* why) const {
  std::ostringstream err;
  std::string stage_why;
  if (!(constraint_weight > 0.0) || !std::isfinite(constraint_weight))
    err << "constraint_weight: expected a finite w > 0, got " << constraint_weight;
  else if (outer_iterations < 1) err << "outer_iterations: expected ≥ 1, got " << outer_iterations;
  else if (first_frame_extra_iterations < 0)
    err << "first_frame_extra_iterations: expected ≥ 0, got " << first_frame_extra_iterations;
  else if (solver_iterations < 1) err << "solver_iterations: expected ≥ 1, got " << solver_iterations;
  else if (!(lost_iou >= 0.0 && lost_iou <= 1.0)) err << "lost_iou: expected in [0, 1], got " << lost_iou;
  else if (roi_margin_px < 0) err << "roi_margin_px: expected ≥ 0 px, got " << roi_margin_px;
  else if (!(convergence_px >= 0.0) || !std::isfinite(convergence_px))
    err << "convergence_px: expected a finite value ≥ 0 px, got " << convergence_px;
  else if (threads < 1) err << "threads: expected ≥ 1, got " << threads;
  else if (!stage.is_valid(&stage_why)) err << stage_why;
  if (why) *why = err.str();
  return err.str().empty();
}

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
  std::string why;
  if (!options_.is_valid(&why)) throw InputError("tracker options: " + why);
  if (cameras_.empty()) throw InputError("tracker: expected at least one camera");
  for (const PinholeCamera& c : cameras_)
    if (c.width != cameras_[0].width || c.height != cameras_[0].height)
      throw InputError("tracker: expected every camera to have the same image size");
  if (static_cast<int>(link_meshes.size()) != mechanism_.num_links())
    throw InputError("tracker: expected one mesh per link (" + std::to_string(mechanism_.num_links()) + "), got " +
                     std::to_string(link_meshes.size()));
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
  for (int k = 0; k < mechanism_.num_links(); ++k) {
    has_occluders_ = has_occluders_ || (roles[k] == LinkRole::kStaticOccluder && !models[k].meshes.empty());
  }
  for (std::size_t c = 0; c < cameras_.size(); ++c) stages_.emplace_back(options_.stage, roles);
  renders_.resize(cameras_.size());
  tracked_renders_.resize(cameras_.size());
  tracked_cache_.resize(cameras_.size());
  tracked_cache_frame_.assign(cameras_.size(), -1);
  view_corrs_.resize(cameras_.size());
  last_segmented_.assign(cameras_.size(), false);
  job_segment_ms_.assign(cameras_.size(), 0.0);
  job_correspond_ms_.assign(cameras_.size(), 0.0);
  job_worker_cpu_ms_.assign(cameras_.size(), 0.0);
  const int workers = std::min(options_.threads, static_cast<int>(cameras_.size())) - 1;
  workers_ = std::make_unique<Workers>(this, std::max(workers, 0), static_cast<int>(cameras_.size()));
}

Tracker::~Tracker() = default;

void Tracker::image_side(int c, bool on_worker) {
  const double cpu0 = on_worker ? thread_cpu_ms() : 0.0;
  auto t = Clock::now();
  stages_[c].segment((*images_)[c], refine_round_);
  job_segment_ms_[c] = ms_since(t);
  t = Clock::now();
  stages_[c].correspond(cameras_[c], &view_corrs_[c]);
  job_correspond_ms_[c] = ms_since(t);
  job_worker_cpu_ms_[c] = on_worker ? thread_cpu_ms() - cpu0 : 0.0;
}

double Tracker::max_motion_px(const State& a, const State& b) {
  forward_kinematics(mechanism_, a, motion_a_);
  forward_kinematics(mechanism_, b, motion_b_);
  double worst = 0.0;
  for (const PinholeCamera& cam : cameras_) {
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
  const PinholeCamera& cam = cameras_[camera];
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
  const cv::Rect roi = expand_roi(bbox, options_.roi_margin_px, size);
  *visible = roi.area() > 0;
  return roi;
}

void Tracker::render_camera(int camera, const State& state, const cv::Rect& roi, bool with_points,
                            bool with_tracked) {
  constexpr int kTrackedCacheMarginPx = 16;
  forward_kinematics(mechanism_, state, chain_);
  render::RenderRequest req;
  req.color = false;
  req.ids = true;
  req.depth = false;
  req.points = with_points;
  req.tracked_ids_only = false;  // the stage tells the static occluders from the background
  req.roi = roi;
  renderer_.render(cameras_[camera], chain_.T_world_link, req, renders_[camera]);
  render::RenderOutput& tracked = tracked_renders_[camera];
  tracked.ids.release();
  if (!with_tracked || !has_occluders_) return;
  render::RenderOutput& cache = tracked_cache_[camera];
  // Frame 0 starts from a rough init.json and moves far: fresh every round there.
  if (frame_ == 0 || tracked_cache_frame_[camera] != frame_ || (cache.roi & roi) != roi) {
    req.points = false;
    req.draw_untracked_links = false;
    req.roi = expand_roi(roi, kTrackedCacheMarginPx, cv::Size(cameras_[camera].width, cameras_[camera].height));
    renderer_.render(cameras_[camera], chain_.T_world_link, req, cache);
    tracked_cache_frame_[camera] = frame_;
  }
  tracked.roi = roi;
  tracked.ids = cache.ids(roi - cache.roi.tl());
}

double Tracker::residual_px(const State& state) const {
  ChainData data = make_chain_data(mechanism_);
  forward_kinematics(mechanism_, state, data);
  double sum = 0.0;
  int n = 0;
  for (std::size_t c = 0; c < cameras_.size(); ++c) {
    for (const ContourCorrespondence& v : view_corrs_[c]) {
      const Vec3 pc = cameras_[c].to_camera(data.T_world_link[v.link] * v.p_link);
      if (!(pc.z() > 1e-9)) continue;
      sum += (cameras_[c].project_camera(pc) - v.image_px).squaredNorm();
      ++n;
    }
  }
  return n > 0 ? std::sqrt(sum / n) : 0.0;
}

State Tracker::predict() const {
  if (!options_.constant_velocity || !has_previous_) return current_;
  State p = current_;
  p.theta = 2.0 * current_.theta - previous_.theta;
  if (!options_.fix_base) p.T_world_base = current_.T_world_base * previous_.T_world_base.inverse() * current_.T_world_base;
  return p;
}

TrackResult Tracker::track(const std::vector<cv::Mat>& images) {
  const auto t_start = Clock::now();
  const int num_cams = static_cast<int>(cameras_.size());
  if (static_cast<int>(images.size()) != num_cams)
    throw InputError("tracker: expected " + std::to_string(num_cams) + " images, got " + std::to_string(images.size()));

  TrackResult result;
  result.correspondences.assign(num_cams, 0);
  result.silhouette_iou.assign(num_cams, 0.0);
  State state = predict();
  State last_start = state;
  const int rounds = options_.outer_iterations + (frame_ == 0 ? options_.first_frame_extra_iterations : 0);

  SolverOptions solve_opts;
  solve_opts.constraint_mode = options_.constraints;
  solve_opts.constraint_weight = options_.constraint_weight;
  solve_opts.fix_base = options_.fix_base;
  solve_opts.max_iterations = options_.solver_iterations;

  bool solved = false;
  bool usable = true;
  bool converged = false;  // the last solve moved the model by at most convergence_px
  std::vector<bool> segmented(num_cams, false);  // in the last round
  images_ = &images;
  for (int it = 0; it < rounds && usable && !converged; ++it) {
    rows_.clear();
    refine_round_ = it > 0;
    // Render every camera on this (the GL) thread; each camera's
    // segmentation and correspondences start as soon as its render is done.
    for (int c = 0; c < num_cams; ++c) {
      view_corrs_[c].clear();
      segmented[c] = false;
      bool visible = false;
      const cv::Rect roi = projected_roi(c, state, &visible);
      if (!visible) continue;
      const auto t = Clock::now();
      render_camera(c, state, roi, true, true);
      result.timing.render_ms += ms_since(t);
      if (!stages_[c].set_projection(renders_[c], tracked_renders_[c])) continue;
      segmented[c] = true;
      workers_->submit(c);
    }
    workers_->finish();
    for (int c = 0; c < num_cams; ++c) {
      if (!segmented[c]) continue;
      result.timing.segment_ms += job_segment_ms_[c];
      result.timing.correspond_ms += job_correspond_ms_[c];
      result.timing.worker_cpu_ms += job_worker_cpu_ms_[c];
      append_to_solver(view_corrs_[c], &rows_);
    }
    if (rows_.empty()) break;
    last_start = state;
    const auto t = Clock::now();
    try {
      const SolverSummary summary = solver_.solve(solve_opts, rows_, state);
      result.solver_iterations += summary.iterations;
    } catch (const InputError&) {
      usable = false;
    }
    if (usable && finite_state(state) && options_.convergence_px > 0.0)
      converged = max_motion_px(last_start, state) <= options_.convergence_px;
    result.timing.solve_ms += ms_since(t);
    if (!usable || !finite_state(state)) {
      state = last_start;
      usable = false;
      converged = false;
      break;
    }
    solved = true;
    ++result.iterations;
  }
  images_ = nullptr;
  for (int c = 0; c < num_cams; ++c) result.correspondences[c] = static_cast<int>(view_corrs_[c].size());
  if (!solved) state = current_;  // an unusable frame keeps the previous state

  if (solved && options_.compare_hard) {
    State hard = last_start;
    SolverOptions hard_opts = solve_opts;
    hard_opts.constraint_mode = ConstraintMode::kHard;
    hard_opts.max_iterations = std::max(50, options_.solver_iterations);
    State soft = last_start;
    SolverOptions soft_opts = hard_opts;
    soft_opts.constraint_mode = options_.constraints;
    try {
      // Both from the same start with the same iteration budget, so the
      // difference is the constraint treatment alone.
      solver_.solve(soft_opts, rows_, soft);
      hard_solver_.solve(hard_opts, rows_, hard);
      double worst = 0.0;
      for (int j = 0; j < mechanism_.num_joints(); ++j)
        if (mechanism_.joints[j].type == JointType::kRevolute)
          worst = std::max(worst, std::abs(soft.theta[j] - hard.theta[j]) * 180.0 / M_PI);
      result.soft_hard_deg = std::isfinite(worst) ? worst : 0.0;
    } catch (const InputError&) {
      result.soft_hard_deg = 0.0;
    }
  }

  // Final silhouettes: the solved model rendered in each segmentation's ROI
  // (after a converged round: the round's own render, at most
  // convergence_px from the solved state).
  bool low_iou = false;
  for (int c = 0; c < num_cams; ++c) {
    if (!segmented[c]) {
      low_iou = true;
      continue;
    }
    if (converged) {
      result.silhouette_iou[c] = stages_[c].projection_iou();
      if (result.silhouette_iou[c] < options_.lost_iou) low_iou = true;
      continue;
    }
    const auto t = Clock::now();
    render_camera(c, state, stages_[c].roi(), false, false);
    result.timing.render_ms += ms_since(t);
    result.silhouette_iou[c] = stages_[c].iou_with(renders_[c]);
    if (result.silhouette_iou[c] < options_.lost_iou) low_iou = true;
  }
  last_segmented_ = segmented;
  result.residual_px = solved ? residual_px(state) : 0.0;
  result.lost = !solved || low_iou || rows_.empty();
  result.state = state;

  previous_ = current_;
  // No velocity from or across a lost frame: the next one starts from the state.
  has_previous_ = frame_ > 0 && !result.lost && !last_lost_;
  last_lost_ = result.lost;
  current_ = state;
  ++frame_;
  result.timing.total_ms = ms_since(t_start);
  return result;
}

}  // namespace lct

namespace lct {

TrackerOptions tracker_options_from(const TrackerDefaults& d) {
  TrackerOptions o;
  o.constraints = d.constraints;
  o.constraint_weight = d.constraint_weight;
  o.fix_base = d.fix_base;
  o.outer_iterations = d.outer_iterations;
  o.lost_iou = d.lost_iou;
  o.stage.segmentation.lambda = d.segmentation.lambda;
  o.stage.segmentation.window_px = d.segmentation.window_px;
  o.stage.segmentation.iterations = d.segmentation.iterations;
  return o;
}

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

TrackRunSummary track_sequence(const TrackRunOptions& run) {
  Sequence seq(run.sequence);
  const Scenario& scenario = seq.scenario();
  TrackerOptions options = tracker_options_from(scenario.tracker);
  if (run.constraints) options.constraints = *run.constraints;
  if (run.constraint_weight) options.constraint_weight = *run.constraint_weight;
  options.compare_hard = run.compare_hard;
  if (run.adjust) run.adjust(options);
  std::string why;
  if (!options.is_valid(&why)) throw InputError("tracker options: " + why);
  if (!run.debug_dir.empty()) std::filesystem::create_directories(run.debug_dir);

  Tracker tracker(scenario.mechanism, scenario.link_meshes, seq.cameras(), options, seq.init_state());
  TrackRunSummary summary;
  summary.track = make_state_file(scenario.mechanism);
  std::vector<double> times, cpu, t_render, t_segment, t_correspond, t_solve, t_undistort;
  double decode_total = 0.0;
  SequenceFrame frame;
  std::vector<cv::Mat> undistorted(seq.num_cameras());
  while (seq.next(&frame)) {
    decode_total += frame.decode_ms;
    const auto t0 = Clock::now();
    const double cpu0 = thread_cpu_ms();
    for (int c = 0; c < seq.num_cameras(); ++c) seq.undistort(c, frame.images[c], &undistorted[c]);
    const double undistort_ms = ms_since(t0);
    TrackResult r = tracker.track(undistorted);
    r.timing.undistort_ms = undistort_ms;
    const double time_ms = undistort_ms + r.timing.total_ms;
    const double cpu_ms = thread_cpu_ms() - cpu0 + r.timing.worker_cpu_ms;

    StateFrame out = make_state_frame(scenario.mechanism, r.state, frame.index);
    FrameExtras& x = out.extras;
    x.set("time_ms", time_ms);
    x.set("iterations", static_cast<double>(r.iterations));
    x.set("solver_iterations", static_cast<double>(r.solver_iterations));
    x.set("correspondences", std::vector<double>(r.correspondences.begin(), r.correspondences.end()));
    x.set("residual_px", r.residual_px);
    x.set("silhouette_iou", r.silhouette_iou);
    x.set("lost", r.lost);
    if (options.compare_hard) x.set("soft_hard_deg", r.soft_hard_deg);
    x.set("time_render_ms", r.timing.render_ms);
    x.set("time_segment_ms", r.timing.segment_ms);
    x.set("time_correspond_ms", r.timing.correspond_ms);
    x.set("time_solve_ms", r.timing.solve_ms);
    x.set("time_undistort_ms", undistort_ms);
    x.set("cpu_ms", cpu_ms);
    summary.track.frames.push_back(std::move(out));

    times.push_back(time_ms);
    cpu.push_back(cpu_ms);
    t_render.push_back(r.timing.render_ms);
    t_segment.push_back(r.timing.segment_ms);
    t_correspond.push_back(r.timing.correspond_ms);
    t_solve.push_back(r.timing.solve_ms);
    t_undistort.push_back(undistort_ms);
    summary.lost_frames += r.lost ? 1 : 0;
    ++summary.frames;

    if (!run.debug_dir.empty())
      for (int c = 0; c < seq.num_cameras(); ++c)
        write_debug_images(run.debug_dir, frame.index, c, undistorted[c], tracker.stage(c), tracker.segmented(c),
                           tracker.correspondences(c), scenario.mechanism, r.state, seq.cameras()[c]);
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
  summary.decode_ms_per_frame = summary.frames > 0 ? decode_total / summary.frames : 0.0;
  std::filesystem::create_directories(run.out_dir);
  write_state_file(summary.track, run.out_dir / "track.json");
  return summary;
}

}  // namespace lct
