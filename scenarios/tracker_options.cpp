#include "scenarios/tracker_options.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <utility>

#include "core/error.hpp"
#include "scenarios/input_limits.hpp"
#include "scenarios/json_read.hpp"

namespace lct {
namespace {

namespace jr = json_read;
using json = nlohmann::json;
using ojson = nlohmann::ordered_json;

constexpr auto bad = option_error;

/// Each enum's names, one table per enum: read, written and listed in
/// errors from the same entries (the first entry is the fallback name).
template <class E>
using NameEntry = std::pair<E, const char*>;
constexpr NameEntry<RobustLoss> kRobustLossNames[] = {
    {RobustLoss::kNone, "none"}, {RobustLoss::kHuber, "huber"}, {RobustLoss::kTukey, "tukey"}};
constexpr NameEntry<ConstraintMode> kConstraintModeNames[] = {
    {ConstraintMode::kSoft, "soft"}, {ConstraintMode::kHard, "hard"}, {ConstraintMode::kOff, "off"}};
constexpr NameEntry<InitSearch> kInitSearchNames[] = {
    {InitSearch::kAuto, "auto"}, {InitSearch::kAlways, "always"}, {InitSearch::kOff, "off"}};
constexpr NameEntry<TrackProfile> kTrackProfileNames[] = {{TrackProfile::kPaper, "paper"},
                                                          {TrackProfile::kFast, "fast"}};

template <class E, std::size_t N>
std::optional<E> enum_from_name(const NameEntry<E> (&table)[N], const std::string& name) {
  for (const NameEntry<E>& entry : table)
    if (name == entry.second) return entry.first;
  return std::nullopt;
}

template <class E, std::size_t N>
const char* enum_name(const NameEntry<E> (&table)[N], E value) {
  for (const NameEntry<E>& entry : table)
    if (value == entry.first) return entry.second;
  return table[0].second;
}

/// `"a", "b" or "c"`: the names for an error's "expected ...".
template <class E, std::size_t N>
std::string enum_choices(const NameEntry<E> (&table)[N]) {
  std::string out;
  for (std::size_t i = 0; i < N; ++i)
    out += (i == 0 ? "" : i + 1 == N ? " or " : ", ") + std::string("\"") + table[i].second + "\"";
  return out;
}

std::optional<OptionError> prefixed(const std::string& prefix, std::optional<OptionError> e) {
  if (e) e->key = prefix + "." + e->key;
  return e;
}

/// The JSON key of a SolverOptions field in the "tracker" object: the three
/// the scenario files have always had sit at its top level, the rest in
/// "solver".
std::string solver_key(const std::string& field) {
  if (field == "constraint_mode") return "constraints";
  if (field == "constraint_weight" || field == "fix_base") return field;
  return "solver." + field;
}

/// The one list of every tracker key: `v(key, member)` for each option of a
/// struct, used by the reader and by the writer.
template <class O, class V>
void visit_segmentation(O& o, V&& v) {
  v("lambda", o.lambda);
  v("nu", o.nu);
  v("window_px", o.window_px);
  v("heaviside_eps_px", o.heaviside_eps_px);
  v("iterations", o.iterations);
  v("near_iterations", o.near_iterations);
  v("refine_iterations", o.refine_iterations);
  v("time_step", o.time_step);
  v("stats_every", o.stats_every);
  v("reinit_every", o.reinit_every);
  v("near_stats_every", o.near_stats_every);
  v("near_reinit_every", o.near_reinit_every);
  v("band_px", o.band_px);
  v("min_sigma", o.min_sigma);
  v("max_log_ratio", o.max_log_ratio);
}

template <class O, class V>
void visit_correspondences(O& o, V&& v) {
  v("max_distance_px", o.max_distance_px);
  v("sample_stride_px", o.sample_stride_px);
  v("robust", o.robust);
  v("robust_scale_px", o.robust_scale_px);
}

template <class O, class V>
void visit_depth(O& o, V&& v) {
  v("stride_px", o.stride_px);
  v("weight", o.weight);
  v("point_weight", o.point_weight);
  v("occlusion_mm", o.occlusion_mm);
  v("max_distance_mm", o.max_distance_mm);
  v("max_grazing_deg", o.max_grazing_deg);
  v("robust", o.robust);
  v("robust_scale_mm", o.robust_scale_mm);
  v("contours", o.contours);
}

template <class O, class V>
void visit_region(O& o, V&& v) {
  v("stride_px", o.stride_px);
  v("line_px", o.line_px);
  v("learning_rate", o.learning_rate);
  v("agree_px", o.agree_px);
  v("robust", o.robust);
  v("robust_scale_px", o.robust_scale_px);
}

/// SolverOptions below "solver" (constraints, constraint_weight and
/// fix_base are visited at the top level, see visit_tracker).
template <class O, class V>
void visit_solver(O& o, V&& v) {
  v("max_iterations", o.max_iterations);
  v("lm_initial_lambda", o.lm_initial_lambda);
  v("lm_max_lambda", o.lm_max_lambda);
  v("function_tolerance", o.function_tolerance);
  v("step_tolerance", o.step_tolerance);
  v("hard_tolerance_m", o.hard_tolerance_m);
  v("max_restoration_iterations", o.max_restoration_iterations);
}

template <class O, class V>
void visit_tracker(O& o, V&& v) {
  v("constraints", o.solver.constraint_mode);
  v("constraint_weight", o.solver.constraint_weight);
  v("fix_base", o.solver.fix_base);
  v("modalities", o.modalities);
  v("outer_iterations", o.outer_iterations);
  v("convergence_px", o.convergence_px);
  v("threads", o.threads);
  v("extrapolation_max_ratio", o.extrapolation_max_ratio);
  v("first_frame_extra_iterations", o.first_frame_extra_iterations);
  v("constant_velocity", o.constant_velocity);
  v("lost_iou", o.lost_iou);
  v("lost_gap_px", o.lost_gap_px);
  v("lost_gap_ratio", o.lost_gap_ratio);
  v("lost_gap_floor_mrad", o.lost_gap_floor_mrad);
  v("retry_gap_floor_px", o.retry_gap_floor_px);
  v("retry_confirm_px", o.retry_confirm_px);
  v("retry_confirmed_ratio", o.retry_confirmed_ratio);
  v("lost_contrast_ratio", o.lost_contrast_ratio);
  v("lost_baseline_frames", o.lost_baseline_frames);
  v("lost_baseline_min_frames", o.lost_baseline_min_frames);
  v("lost_baseline_quantile", o.lost_baseline_quantile);
  v("pyramid_levels", o.pyramid_levels);
  v("pyramid_min_width_px", o.pyramid_min_width_px);
  v("pyramid_rounds", o.pyramid_rounds);
  v("coarse_motion_px", o.coarse_motion_px);
  v("coarse_rounds", o.coarse_rounds);
  v("init_search", o.init_search);
  v("recovery", o.recovery);
  v("recovery_hypotheses", o.recovery_hypotheses);
  v("recovery_candidates", o.recovery_candidates);
  v("compare_hard", o.compare_hard);
  v("roi_margin_px", o.roi_margin_px);
}

/// Reads members of one object; the key list for unknown-key warnings is
/// collected from the same visit.
struct Reader {
  const jr::Context& ctx;
  const json& obj;
  const std::string& path;

  void operator()(const char* key, double& out) const { out = jr::number_or(ctx, obj, path, key, out); }
  void operator()(const char* key, int& out) const { out = jr::integer_or(ctx, obj, path, key, out); }
  void operator()(const char* key, bool& out) const { out = jr::boolean_or(ctx, obj, path, key, out); }
  /// A name read into an enum by its table.
  template <class E, std::size_t N>
  void name(const char* key, E& out, const NameEntry<E> (&table)[N]) const {
    const json* v = jr::optional(obj, key);
    if (!v) return;
    const std::string n = jr::string(ctx, *v, jr::join(path, key));
    const std::optional<E> e = enum_from_name(table, n);
    if (!e) jr::fail(ctx, jr::join(path, key), "expected " + enum_choices(table) + ", got \"" + n + "\"");
    out = *e;
  }
  void operator()(const char* key, RobustLoss& out) const { name(key, out, kRobustLossNames); }
  void operator()(const char* key, ConstraintMode& out) const { name(key, out, kConstraintModeNames); }
  void operator()(const char* key, InitSearch& out) const { name(key, out, kInitSearchNames); }
  void operator()(const char* key, std::vector<std::string>& out) const {
    const json* v = jr::optional(obj, key);
    if (!v) return;
    const std::string p = jr::join(path, key);
    if (!v->is_array() || v->empty()) jr::fail(ctx, p, "expected a non-empty list of modality names");
    out.clear();
    for (std::size_t i = 0; i < v->size(); ++i) out.push_back(jr::string(ctx, (*v)[i], jr::join(p, i)));
  }
};

struct Writer {
  ojson& out;
  void operator()(const char* key, double v) const { out[key] = v; }
  void operator()(const char* key, int v) const { out[key] = v; }
  void operator()(const char* key, bool v) const { out[key] = v; }
  void operator()(const char* key, RobustLoss v) const { out[key] = robust_loss_name(v); }
  void operator()(const char* key, ConstraintMode v) const { out[key] = constraint_mode_name(v); }
  void operator()(const char* key, InitSearch v) const { out[key] = init_search_name(v); }
  void operator()(const char* key, const std::vector<std::string>& v) const { out[key] = v; }
};

/// The keys a visit names (for expect_object's unknown-key warnings).
struct KeyCollector {
  std::vector<std::string>& keys;
  template <class T>
  void operator()(const char* key, const T&) const {
    keys.emplace_back(key);
  }
};

template <class Visit, class O>
void read_object(const jr::Context& ctx, const json& j, const std::string& path, O& o, Visit visit,
                 UnknownKeys unknown, std::vector<std::string> extra_keys = {}) {
  std::vector<std::string> keys = std::move(extra_keys);
  visit(o, KeyCollector{keys});
  jr::expect_object(ctx, j, path, keys);
  if (unknown == UnknownKeys::kReject)
    for (auto it = j.begin(); it != j.end(); ++it)
      if (std::find(keys.begin(), keys.end(), it.key()) == keys.end())
        jr::fail(ctx, jr::join(path, it.key()), "not a tracker option (scenarios/README.md, \"Tracker options\", lists them)");
  visit(o, Reader{ctx, j, path});
}

}  // namespace

std::optional<RobustLoss> robust_loss_from_name(const std::string& name) { return enum_from_name(kRobustLossNames, name); }
const char* robust_loss_name(RobustLoss loss) { return enum_name(kRobustLossNames, loss); }

std::optional<ConstraintMode> constraint_mode_from_name(const std::string& name) {
  return enum_from_name(kConstraintModeNames, name);
}
const char* constraint_mode_name(ConstraintMode mode) { return enum_name(kConstraintModeNames, mode); }

std::optional<InitSearch> init_search_from_name(const std::string& name) {
  return enum_from_name(kInitSearchNames, name);
}
const char* init_search_name(InitSearch search) { return enum_name(kInitSearchNames, search); }

std::optional<TrackProfile> track_profile_from_name(const std::string& name) {
  return enum_from_name(kTrackProfileNames, name);
}
const char* track_profile_name(TrackProfile profile) { return enum_name(kTrackProfileNames, profile); }
std::string track_profile_choices() { return enum_choices(kTrackProfileNames); }

TrackerOptions with_profile(TrackerOptions options, TrackProfile profile) {
  if (profile == TrackProfile::kFast) {
    std::vector<std::string>& m = options.modalities;
    const bool has_region = std::find(m.begin(), m.end(), "region") != m.end();
    const auto silhouette = std::find(m.begin(), m.end(), "silhouette");
    if (silhouette != m.end()) {
      if (has_region) {
        m.erase(silhouette);
      } else {
        *silhouette = "region";
      }
    } else if (!has_region) {
      m.insert(m.begin(), "region");
    }
    // Extrapolation over the rounds makes up for the level set's creep; the
    // lines' sub-pixel steps do not creep, and on the 4-stage pantograph it
    // ran them off from frame 2 (BENCHMARKS.md "The fast profile").
    options.extrapolation_max_ratio = 0.0;
  }
  return options;
}

std::optional<OptionError> SegmentationOptions::check() const {
  if (!(lambda >= 0.0) || !std::isfinite(lambda)) return bad("lambda", lambda, "a finite value >= 0");
  if (!(nu >= 0.0) || !std::isfinite(nu)) return bad("nu", nu, "a finite value >= 0");
  if (window_px < 3 || window_px % 2 == 0 || window_px > limits::kMaxImageSide)
    return bad("window_px", window_px, "an odd integer in [3, " + std::to_string(limits::kMaxImageSide) + "]");
  if (!(heaviside_eps_px >= 0.25 && heaviside_eps_px <= 10.0))
    return bad("heaviside_eps_px", heaviside_eps_px, "a value in [0.25, 10] px");
  const std::string it_range = "an integer in [0, " + std::to_string(limits::kMaxTrackerIterations) + "]";
  if (iterations < 0 || iterations > limits::kMaxTrackerIterations) return bad("iterations", iterations, it_range);
  if (near_iterations < 0 || near_iterations > limits::kMaxTrackerIterations)
    return bad("near_iterations", near_iterations, it_range);
  if (refine_iterations < 0 || refine_iterations > limits::kMaxTrackerIterations)
    return bad("refine_iterations", refine_iterations, it_range);
  if (!(time_step > 0.0 && time_step <= 2.0)) return bad("time_step", time_step, "a value in (0, 2]");
  if (stats_every < 1) return bad("stats_every", stats_every, "an integer >= 1");
  if (reinit_every < 1) return bad("reinit_every", reinit_every, "an integer >= 1");
  if (near_stats_every < 1) return bad("near_stats_every", near_stats_every, "an integer >= 1");
  if (near_reinit_every < 1) return bad("near_reinit_every", near_reinit_every, "an integer >= 1");
  if (!(band_px >= 3.0 * heaviside_eps_px && band_px <= 64.0))
    return bad("band_px", band_px, "a value in [3 * heaviside_eps_px, 64] px");
  if (!(min_sigma > 0.0) || !std::isfinite(min_sigma)) return bad("min_sigma", min_sigma, "a finite value > 0");
  if (!(max_log_ratio > 0.0) || !std::isfinite(max_log_ratio))
    return bad("max_log_ratio", max_log_ratio, "a finite value > 0");
  return std::nullopt;
}

bool SegmentationOptions::is_valid(std::string* why) const { return valid_or_explain(check(), "SegmentationOptions", why); }

std::optional<OptionError> CorrespondenceOptions::check() const {
  if (!(max_distance_px > 0.0) || !std::isfinite(max_distance_px))
    return bad("max_distance_px", max_distance_px, "a finite value > 0");
  if (sample_stride_px < 1) return bad("sample_stride_px", sample_stride_px, "an integer >= 1");
  if (robust != RobustLoss::kNone && (!(robust_scale_px > 0.0) || !std::isfinite(robust_scale_px)))
    return bad("robust_scale_px", robust_scale_px, "a finite value > 0");
  return std::nullopt;
}

bool CorrespondenceOptions::is_valid(std::string* why) const { return valid_or_explain(check(), "CorrespondenceOptions", why); }

std::optional<OptionError> DepthOptions::check() const {
  if (stride_px < 1 || stride_px > limits::kMaxImageSide) return bad("stride_px", stride_px, "an integer in [1, 4096] px");
  if (!(weight >= 0.0) || !std::isfinite(weight)) return bad("weight", weight, "a finite value >= 0");
  if (!(point_weight >= 0.0) || !std::isfinite(point_weight))
    return bad("point_weight", point_weight, "a finite value >= 0");
  if (!(occlusion_mm > 0.0) || !std::isfinite(occlusion_mm)) return bad("occlusion_mm", occlusion_mm, "a finite value > 0 mm");
  if (!(max_distance_mm > 0.0) || !std::isfinite(max_distance_mm))
    return bad("max_distance_mm", max_distance_mm, "a finite value > 0 mm");
  if (!(max_grazing_deg > 0.0 && max_grazing_deg <= 90.0))
    return bad("max_grazing_deg", max_grazing_deg, "an angle in (0, 90] degrees");
  if (robust != RobustLoss::kNone && (!(robust_scale_mm > 0.0) || !std::isfinite(robust_scale_mm)))
    return bad("robust_scale_mm", robust_scale_mm, "a finite value > 0 mm");
  return std::nullopt;
}

bool DepthOptions::is_valid(std::string* why) const { return valid_or_explain(check(), "DepthOptions", why); }

std::optional<OptionError> RegionOptions::check() const {
  if (stride_px < 1 || stride_px > limits::kMaxImageSide) return bad("stride_px", stride_px, "an integer in [1, 4096] px");
  if (line_px < 2 || line_px > 256) return bad("line_px", line_px, "an integer in [2, 256] px");
  if (!(learning_rate > 0.0 && learning_rate <= 1.0)) return bad("learning_rate", learning_rate, "a value in (0, 1]");
  if (!(agree_px > 0.0) || !std::isfinite(agree_px)) return bad("agree_px", agree_px, "a finite value > 0 px");
  if (robust != RobustLoss::kNone && (!(robust_scale_px > 0.0) || !std::isfinite(robust_scale_px)))
    return bad("robust_scale_px", robust_scale_px, "a finite value > 0 px");
  return std::nullopt;
}

bool RegionOptions::is_valid(std::string* why) const { return valid_or_explain(check(), "RegionOptions", why); }

SolverOptions default_tracker_solver_options() {
  SolverOptions o;
  o.max_iterations = 10;
  return o;
}

std::optional<OptionError> TrackerOptions::check() const {
  if (std::optional<OptionError> e = solver.check()) {
    e->key = solver_key(e->key);
    return e;
  }
  if (modalities.empty()) return OptionError{"modalities", "expected at least one modality"};
  for (std::size_t i = 0; i < modalities.size(); ++i)
    for (std::size_t k = 0; k < i; ++k)
      if (modalities[k] == modalities[i])
        return OptionError{"modalities[" + std::to_string(i) + "]", "expected each modality once, got \"" + modalities[i] + "\" again"};
  const int max_it = limits::kMaxTrackerIterations, max_hyp = limits::kMaxSearchHypotheses;
  const auto range = [](int lo, int hi) { return "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]"; };
  if (outer_iterations < 1 || outer_iterations > max_it) return bad("outer_iterations", outer_iterations, range(1, max_it));
  if (!(convergence_px >= 0.0) || !std::isfinite(convergence_px))
    return bad("convergence_px", convergence_px, "a finite value >= 0 px");
  if (threads < 1 || threads > limits::kMaxThreads) return bad("threads", threads, range(1, limits::kMaxThreads));
  if (!(extrapolation_max_ratio >= 0.0 && extrapolation_max_ratio < 1.0))
    return bad("extrapolation_max_ratio", extrapolation_max_ratio, "a ratio in [0, 1) (0: no extrapolation)");
  if (first_frame_extra_iterations < 0 || first_frame_extra_iterations > max_it)
    return bad("first_frame_extra_iterations", first_frame_extra_iterations, range(0, max_it));
  if (!(lost_iou >= 0.0 && lost_iou <= 1.0)) return bad("lost_iou", lost_iou, "an IoU in [0, 1]");
  if (!(lost_gap_px > 0.0) || !std::isfinite(lost_gap_px)) return bad("lost_gap_px", lost_gap_px, "a finite value > 0 px");
  if (!(lost_gap_ratio == 0.0 || lost_gap_ratio >= 1.0) || !std::isfinite(lost_gap_ratio))
    return bad("lost_gap_ratio", lost_gap_ratio, "0 (no relative limit) or a finite ratio >= 1");
  if (!(lost_gap_floor_mrad > 0.0) || !std::isfinite(lost_gap_floor_mrad))
    return bad("lost_gap_floor_mrad", lost_gap_floor_mrad, "a finite value > 0 mrad");
  if (!(retry_gap_floor_px > 0.0) || !std::isfinite(retry_gap_floor_px))
    return bad("retry_gap_floor_px", retry_gap_floor_px, "a finite value > 0 px");
  if (!(retry_confirm_px >= 0.0) || !std::isfinite(retry_confirm_px))
    return bad("retry_confirm_px", retry_confirm_px, "a finite value >= 0 px (0: no confirmation)");
  if (!(retry_confirmed_ratio >= 1.0) || !std::isfinite(retry_confirmed_ratio))
    return bad("retry_confirmed_ratio", retry_confirmed_ratio, "a finite ratio >= 1");
  if (!(lost_contrast_ratio >= 0.0 && lost_contrast_ratio < 1.0))
    return bad("lost_contrast_ratio", lost_contrast_ratio, "a ratio in [0, 1)");
  if (lost_baseline_frames < 1) return bad("lost_baseline_frames", lost_baseline_frames, "an integer >= 1");
  if (lost_baseline_min_frames < 1 || lost_baseline_min_frames > lost_baseline_frames)
    return bad("lost_baseline_min_frames", lost_baseline_min_frames, "an integer in [1, lost_baseline_frames]");
  if (!(lost_baseline_quantile >= 0.0 && lost_baseline_quantile <= 1.0))
    return bad("lost_baseline_quantile", lost_baseline_quantile, "a quantile in [0, 1]");
  if (pyramid_levels < 0 || pyramid_levels > 6) return bad("pyramid_levels", pyramid_levels, "an integer in [0, 6]");
  if (!(pyramid_min_width_px >= 0.0) || !std::isfinite(pyramid_min_width_px))
    return bad("pyramid_min_width_px", pyramid_min_width_px, "a finite value >= 0 px");
  if (pyramid_rounds < 1 || pyramid_rounds > max_it) return bad("pyramid_rounds", pyramid_rounds, range(1, max_it));
  if (coarse_rounds < 1 || coarse_rounds > max_it) return bad("coarse_rounds", coarse_rounds, range(1, max_it));
  if (!(coarse_motion_px >= 0.0) || !std::isfinite(coarse_motion_px))
    return bad("coarse_motion_px", coarse_motion_px, "a finite value >= 0 px");
  if (recovery_hypotheses < 1 || recovery_hypotheses > max_hyp)
    return bad("recovery_hypotheses", recovery_hypotheses, range(1, max_hyp));
  if (recovery_candidates < 1 || recovery_candidates > max_hyp)
    return bad("recovery_candidates", recovery_candidates, range(1, max_hyp));
  if (roi_margin_px < 0) return bad("roi_margin_px", roi_margin_px, "an integer >= 0 px");
  if (std::optional<OptionError> e = prefixed("segmentation", segmentation.check())) return e;
  if (std::optional<OptionError> e = prefixed("correspondences", correspondences.check())) return e;
  if (std::optional<OptionError> e = prefixed("depth", depth.check())) return e;
  if (std::optional<OptionError> e = prefixed("region", region.check())) return e;
  return std::nullopt;
}

TrackerOptions parse_tracker_options(const json& j, const std::string& file, const std::string& path,
                                     const TrackerOptions& base, std::vector<std::string>* warnings,
                                     UnknownKeys unknown) {
  const jr::Context ctx{file, warnings};
  TrackerOptions o = base;
  // The flag's floor was a pixel count until it became an angle: sequences
  // synthesized before carry the old key (synth writes every option).
  const char* const replaced_floor = "lost_gap_floor_px";
  if (j.is_object() && j.contains(replaced_floor)) {
    const std::string what = std::string("replaced by lost_gap_floor_mrad (the floor as an angle, × the camera's focal "
                                         "length; 0.2 px at a focal length of 300 px is 0.67 mrad)");
    if (unknown == UnknownKeys::kReject) jr::fail(ctx, jr::join(path, replaced_floor), what);
    if (warnings) warnings->push_back(file + ": " + jr::join(path, replaced_floor) + ": " + what + ": ignored");
  }
  read_object(ctx, j, path, o, [](auto& t, auto&& v) { visit_tracker(t, v); }, unknown,
              {"solver", "segmentation", "correspondences", "depth", "region", replaced_floor});
  if (const json* s = jr::optional(j, "solver"))
    read_object(ctx, *s, jr::join(path, "solver"), o.solver, [](auto& t, auto&& v) { visit_solver(t, v); }, unknown);
  if (const json* s = jr::optional(j, "segmentation"))
    read_object(ctx, *s, jr::join(path, "segmentation"), o.segmentation,
                [](auto& t, auto&& v) { visit_segmentation(t, v); }, unknown);
  if (const json* s = jr::optional(j, "correspondences"))
    read_object(ctx, *s, jr::join(path, "correspondences"), o.correspondences,
                [](auto& t, auto&& v) { visit_correspondences(t, v); }, unknown);
  if (const json* s = jr::optional(j, "depth"))
    read_object(ctx, *s, jr::join(path, "depth"), o.depth, [](auto& t, auto&& v) { visit_depth(t, v); }, unknown);
  if (const json* s = jr::optional(j, "region"))
    read_object(ctx, *s, jr::join(path, "region"), o.region, [](auto& t, auto&& v) { visit_region(t, v); }, unknown);
  if (const std::optional<OptionError> e = o.check()) jr::fail(ctx, jr::join(path, e->key), e->expected);
  return o;
}

ojson tracker_options_json(const TrackerOptions& o) {
  ojson out = ojson::object();
  visit_tracker(o, Writer{out});
  ojson solver = ojson::object();
  visit_solver(o.solver, Writer{solver});
  out["solver"] = solver;
  ojson seg = ojson::object();
  visit_segmentation(o.segmentation, Writer{seg});
  out["segmentation"] = seg;
  ojson corr = ojson::object();
  visit_correspondences(o.correspondences, Writer{corr});
  out["correspondences"] = corr;
  ojson depth = ojson::object();
  visit_depth(o.depth, Writer{depth});
  out["depth"] = depth;
  ojson region = ojson::object();
  visit_region(o.region, Writer{region});
  out["region"] = region;
  return out;
}

}  // namespace lct
