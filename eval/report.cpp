#include "eval/report.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <sstream>
#include <type_traits>

#include "core/constraints.hpp"
#include "core/error.hpp"
#include "core/kinematics.hpp"
#include "scenarios/io_util.hpp"
#include "scenarios/mechanism_io.hpp"
#include "scenarios/sequence_manifest.hpp"
#include "scenarios/track_extras.hpp"

namespace lct::eval {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr double kMToMm = 1000.0;

std::string join_names(const std::vector<std::string>& names) {
  std::string s = "[";
  for (std::size_t i = 0; i < names.size(); ++i) s += (i ? ", \"" : "\"") + names[i] + "\"";
  return s + "]";
}

RmsMax rms_max_of_abs(const std::vector<double>& values) {
  std::vector<double> a(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) a[i] = std::abs(values[i]);
  const Stats s = compute_stats(a);
  return {s.rms, s.max};
}

/// The finite values of one TrackFrameInfo field over frames 1.. (numbers,
/// or every element of an array, or each array's sum with sum_array); *present
/// tells whether any frame has the field.
template <class Field>
std::vector<double> finite_field(const std::vector<TrackFrameInfo>& info, Field field, bool sum_array, bool* present) {
  std::vector<double> out;
  *present = false;
  for (std::size_t f = 1; f < info.size(); ++f) {
    const auto& v = info[f].*field;
    if (!v) continue;
    *present = true;
    if constexpr (std::is_same_v<std::decay_t<decltype(*v)>, std::vector<double>>) {
      double sum = 0.0;
      bool any = false;
      for (double e : *v) {
        if (!std::isfinite(e)) continue;
        if (sum_array) {
          sum += e;
          any = true;
        } else {
          out.push_back(e);
        }
      }
      if (sum_array && any) out.push_back(sum);
    } else {
      if (std::isfinite(*v)) out.push_back(*v);
    }
  }
  return out;
}

nlohmann::ordered_json rms_max_json(const RmsMax& e) { return {{"rms", e.rms}, {"max", e.max}}; }

nlohmann::ordered_json stats_json(const Stats& s, std::initializer_list<const char*> keys) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const char* k : keys) {
    const std::string key = k;
    if (key == "mean") j["mean"] = s.mean;
    if (key == "rms") j["rms"] = s.rms;
    if (key == "max") j["max"] = s.max;
    if (key == "min") j["min"] = s.min;
    if (key == "median") j["median"] = s.median;
    if (key == "p95") j["p95"] = s.p95;
  }
  return j;
}

nlohmann::ordered_json figures_json(const TrackFigures& t) {
  nlohmann::ordered_json j;
  j["frames"] = t.frames;
  j["evaluated_frames"] = t.evaluated_frames;
  j["lost_frames"] = t.lost_frames;
  j["recovered"] = t.recovered;
  j["ground_truth"] = t.has_ground_truth;
  if (t.loss_detection) {
    const TrackFigures::LossDetection& d = *t.loss_detection;
    j["lost_flag"] = {{"off_5deg_frames", d.off_frames}, {"off_5deg_flagged", d.off_flagged},
                      {"within_2deg_frames", d.good_frames}, {"within_2deg_flagged", d.good_flagged},
                      {"out_of_view_frames", d.out_of_view_frames}, {"out_of_view_flagged", d.out_of_view_flagged},
                      {"base_off_frames", d.base_off_frames}, {"base_off_flagged", d.base_off_flagged}};
  }
  if (t.joint_angle_error_deg) {
    nlohmann::ordered_json e = rms_max_json(*t.joint_angle_error_deg);
    nlohmann::ordered_json per = nlohmann::ordered_json::object();
    for (const auto& [name, v] : t.joint_angle_per_joint_deg) per[name] = rms_max_json(v);
    e["per_joint"] = per;
    j["joint_angle_error_deg"] = e;
  }
  if (t.tracked_joint_angle_error_deg) j["tracked_joint_angle_error_deg"] = rms_max_json(*t.tracked_joint_angle_error_deg);
  if (t.joint_offset_error_mm) {
    nlohmann::ordered_json e = rms_max_json(*t.joint_offset_error_mm);
    nlohmann::ordered_json per = nlohmann::ordered_json::object();
    for (const auto& [name, v] : t.joint_offset_per_joint_mm) per[name] = rms_max_json(v);
    e["per_joint"] = per;
    j["joint_offset_error_mm"] = e;
  }
  if (t.base_rotation_error_deg) j["base_rotation_error_deg"] = rms_max_json(*t.base_rotation_error_deg);
  if (t.base_translation_error_mm) {
    nlohmann::ordered_json e = rms_max_json(*t.base_translation_error_mm);
    e["axis_rms"] = {t.base_translation_axis_rms_mm[0], t.base_translation_axis_rms_mm[1], t.base_translation_axis_rms_mm[2]};
    j["base_translation_error_mm"] = e;
  }
  if (t.ground_plane_deviation_mm) j["ground_plane_deviation_mm"] = stats_json(*t.ground_plane_deviation_mm, {"mean", "rms", "max"});
  j["constraint_deviation_mm"] = stats_json(t.constraint_deviation_mm, {"mean", "max"});
  if (t.soft_hard_max_deg) j["soft_hard_deg"] = {{"max", *t.soft_hard_max_deg}};
  if (t.timing_ms) j["timing_ms"] = stats_json(*t.timing_ms, {"median", "p95"});
  if (t.silhouette_iou) j["silhouette_iou"] = stats_json(*t.silhouette_iou, {"mean", "min", "median"});
  if (t.confidence) j["confidence"] = stats_json(*t.confidence, {"mean", "min", "median"});
  if (t.residual_px) j["residual_px"] = stats_json(*t.residual_px, {"mean", "median", "max"});
  if (t.correspondences) j["correspondences"] = stats_json(*t.correspondences, {"mean", "min", "median"});
  if (!t.terminations.empty()) {
    nlohmann::ordered_json term = nlohmann::ordered_json::object();
    for (const auto& [name, count] : t.terminations) term[name] = count;
    j["termination"] = term;
  }
  return j;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

/// The figures that need the truth (joint and base errors, ground plane) or,
/// without it, the base's distance from the declared plane.
void add_truth_figures(const Mechanism& mechanism, const StateFile& track, const StateFile* gt,
                       const std::optional<GroundPlane>& ground_plane, TrackFigures& t) {
  const int n_frames = static_cast<int>(track.frames.size());
  const int n_joints = mechanism.num_joints();
  const FrameSeries& s = t.series;
  if (gt && n_frames > 1) {
    std::vector<double> all_rev, all_pri, tracked_rev;
    std::vector<std::vector<double>> per(n_joints);
    for (int f = 1; f < n_frames; ++f) {
      for (int j = 0; j < n_joints; ++j) {
        const double e = s.joint_error[f][j];
        per[j].push_back(e);
        const bool revolute = mechanism.joints[j].type == JointType::kRevolute;
        (revolute ? all_rev : all_pri).push_back(e);
        if (revolute && !s.lost[f]) tracked_rev.push_back(e);
      }
    }
    if (!tracked_rev.empty()) t.tracked_joint_angle_error_deg = rms_max_of_abs(tracked_rev);
    for (int j = 0; j < n_joints; ++j) {
      auto& target = mechanism.joints[j].type == JointType::kRevolute ? t.joint_angle_per_joint_deg : t.joint_offset_per_joint_mm;
      target.emplace_back(mechanism.joints[j].name, rms_max_of_abs(per[j]));
    }
    if (!all_rev.empty()) t.joint_angle_error_deg = rms_max_of_abs(all_rev);
    if (!all_pri.empty()) t.joint_offset_error_mm = rms_max_of_abs(all_pri);

    std::vector<double> rot, trans;
    std::array<double, 3> sum_sq{0, 0, 0};
    std::vector<double> plane;
    for (int f = 1; f < n_frames; ++f) {
      const SE3& Te = track.frames[f].T_world_base;
      const SE3& Tg = gt->frames[f].T_world_base;
      rot.push_back(rotation_angle_between(Tg.linear(), Te.linear()) * kRadToDeg);
      const Vec3 d = (Te.translation() - Tg.translation()) * kMToMm;
      trans.push_back(d.norm());
      for (int a = 0; a < 3; ++a) sum_sq[a] += d[a] * d[a];
      if (ground_plane) plane.push_back(std::abs(ground_plane->normal_world.dot(d)));
    }
    t.base_rotation_error_deg = rms_max_of_abs(rot);
    t.base_translation_error_mm = rms_max_of_abs(trans);
    for (int a = 0; a < 3; ++a) t.base_translation_axis_rms_mm[a] = std::sqrt(sum_sq[a] / (n_frames - 1));
    if (ground_plane) t.ground_plane_deviation_mm = compute_stats(plane);
  } else if (ground_plane && n_frames > 1) {
    std::vector<double> plane;
    for (int f = 1; f < n_frames; ++f) {
      const Vec3 p = track.frames[f].T_world_base.translation();
      plane.push_back(std::abs(ground_plane->normal_world.dot(p - ground_plane->point_world)) * kMToMm);
    }
    t.ground_plane_deviation_mm = compute_stats(plane);
  }

}

/// The tracker's own per-frame figures (soft_hard_deg, time_ms, IoU,
/// residuals, correspondences) when the track has them.
void add_extra_figures(const std::vector<TrackFrameInfo>& info, TrackFigures& t) {
  bool present = false;
  const std::vector<double> soft_hard = finite_field(info, &TrackFrameInfo::soft_hard_deg, false, &present);
  if (present) t.soft_hard_max_deg = soft_hard.empty() ? 0.0 : compute_stats(soft_hard).max;
  const std::vector<double> time = finite_field(info, &TrackFrameInfo::time_ms, false, &present);
  if (present) t.timing_ms = compute_stats(time);
  const std::vector<double> iou = finite_field(info, &TrackFrameInfo::silhouette_iou, false, &present);
  if (present) t.silhouette_iou = compute_stats(iou);
  const std::vector<double> confidence = finite_field(info, &TrackFrameInfo::confidence, false, &present);
  if (present) t.confidence = compute_stats(confidence);
  const std::vector<double> res = finite_field(info, &TrackFrameInfo::residual_px, false, &present);
  if (present) t.residual_px = compute_stats(res);
  const std::vector<double> corr = finite_field(info, &TrackFrameInfo::correspondences, true, &present);
  if (present) t.correspondences = compute_stats(corr);
  for (std::size_t f = 1; f < info.size(); ++f)
    if (info[f].termination) ++t.terminations[*info[f].termination];
}

}  // namespace

void check_state_matches(const Mechanism& mechanism, const StateFile& file, const std::filesystem::path& path) {
  std::vector<std::string> joints, links;
  for (const Joint& j : mechanism.joints) joints.push_back(j.name);
  for (const Link& l : mechanism.links) links.push_back(l.name);
  if (file.joints != joints) {
    throw InputError(path.string() + ": field 'joints' is " + join_names(file.joints) + ", expected the model's " +
                     join_names(joints));
  }
  if (file.links != links) {
    throw InputError(path.string() + ": field 'links' is " + join_names(file.links) + ", expected the model's " +
                     join_names(links));
  }
}

void check_same_frames(const StateFile& track, const std::filesystem::path& track_path, const StateFile& reference,
                       const std::filesystem::path& reference_path) {
  const std::string ref = reference_path.string();
  if (track.mechanism != reference.mechanism) {
    throw InputError(track_path.string() + ": field 'mechanism' is \"" + track.mechanism + "\", " + ref + " has \"" +
                     reference.mechanism + "\"");
  }
  if (track.joints != reference.joints) {
    throw InputError(track_path.string() + ": field 'joints' is " + join_names(track.joints) + ", " + ref + " has " +
                     join_names(reference.joints));
  }
  if (track.links != reference.links) {
    throw InputError(track_path.string() + ": field 'links' is " + join_names(track.links) + ", " + ref + " has " +
                     join_names(reference.links));
  }
  if (track.frames.size() != reference.frames.size()) {
    throw InputError(track_path.string() + ": field 'frames' has " + std::to_string(track.frames.size()) + " frames, " +
                     ref + " has " + std::to_string(reference.frames.size()));
  }
  for (std::size_t f = 0; f < track.frames.size(); ++f) {
    if (track.frames[f].index != reference.frames[f].index) {
      throw InputError(track_path.string() + ": field 'frames[" + std::to_string(f) + "].index' is " +
                       std::to_string(track.frames[f].index) + ", " + ref + " has " +
                       std::to_string(reference.frames[f].index));
    }
  }
}

TrackFigures evaluate_track(const Mechanism& mechanism, const StateFile& track, const StateFile* gt,
                            const std::optional<GroundPlane>& ground_plane, const std::vector<bool>* in_view) {
  TrackFigures t;
  const int n_frames = static_cast<int>(track.frames.size());
  const int n_joints = mechanism.num_joints();
  t.frames = n_frames;
  t.evaluated_frames = std::max(0, n_frames - 1);
  t.has_ground_truth = gt != nullptr;
  std::vector<TrackFrameInfo> info;
  info.reserve(track.frames.size());
  for (const StateFrame& fr : track.frames) info.push_back(read_track_info(fr.extras));

  // Per-frame series (frame 0 included) and the constraint deviation from the state.
  ChainData data = make_chain_data(mechanism);
  FrameSeries& s = t.series;
  const auto joint_display = [&](int j, double v) {
    return mechanism.joints[j].type == JointType::kRevolute ? v * kRadToDeg : v * kMToMm;
  };
  for (int f = 0; f < n_frames; ++f) {
    const StateFrame& fr = track.frames[f];
    s.index.push_back(fr.index);
    forward_kinematics(mechanism, to_state(fr), data);
    s.constraint_deviation_mm.push_back(constraint_deviation(mechanism, data) * kMToMm);
    std::vector<double> q(n_joints);
    for (int j = 0; j < n_joints; ++j) q[j] = joint_display(j, fr.joints[j]);
    s.joints.push_back(q);
    const Vec3 p = fr.T_world_base.translation() * kMToMm;
    s.base_mm.push_back({p.x(), p.y(), p.z()});
    s.lost.push_back(info[f].lost.value_or(false));
    if (gt) {
      const StateFrame& g = gt->frames[f];
      std::vector<double> qg(n_joints), e(n_joints);
      for (int j = 0; j < n_joints; ++j) {
        qg[j] = joint_display(j, g.joints[j]);
        const double d = joint_difference(mechanism.joints[j], g.joints[j], fr.joints[j]);
        e[j] = d * (mechanism.joints[j].type == JointType::kRevolute ? kRadToDeg : kMToMm);
      }
      s.gt_joints.push_back(qg);
      s.joint_error.push_back(e);
      const Vec3 pg = g.T_world_base.translation() * kMToMm;
      s.gt_base_mm.push_back({pg.x(), pg.y(), pg.z()});
    }
  }

  for (int f = 1; f < n_frames; ++f) {
    t.lost_frames += s.lost[f] ? 1 : 0;
    t.recovered += (!s.lost[f] && s.lost[f - 1]) ? 1 : 0;
  }
  bool any_revolute = false;
  for (const Joint& joint : mechanism.joints) any_revolute = any_revolute || joint.type == JointType::kRevolute;
  if (gt && any_revolute) {
    TrackFigures::LossDetection d;
    // A base the track never moved was fixed (its error is init.json's,
    // which no frame can correct); a free base's error is an accuracy
    // figure of its own (base_*_error), not a verdict on the flag.
    bool base_fixed = true;
    for (int f = 1; f < n_frames && base_fixed; ++f)
      base_fixed = track.frames[f].T_world_base.matrix() == track.frames[0].T_world_base.matrix();
    for (int f = 1; f < n_frames; ++f) {
      double worst = 0.0;
      for (int j = 0; j < n_joints; ++j)
        if (mechanism.joints[j].type == JointType::kRevolute) worst = std::max(worst, std::abs(s.joint_error[f][j]));
      const bool out_of_view = in_view && f < static_cast<int>(in_view->size()) && !(*in_view)[f];
      if (out_of_view) {
        ++d.out_of_view_frames;
        d.out_of_view_flagged += s.lost[f] ? 1 : 0;
      }
      const SE3& Te = track.frames[f].T_world_base;
      const SE3& Tg = gt->frames[f].T_world_base;
      const bool base_off =
          base_fixed && ((Te.translation() - Tg.translation()).norm() * kMToMm > TrackFigures::kLossOffBaseMm ||
                         rotation_angle_between(Tg.linear(), Te.linear()) * kRadToDeg > TrackFigures::kLossOffBaseDeg);
      if (!out_of_view && base_off && worst <= TrackFigures::kLossOffDeg) {
        ++d.base_off_frames;
        d.base_off_flagged += s.lost[f] ? 1 : 0;
      }
      if (out_of_view || base_off || worst > TrackFigures::kLossOffDeg) {
        ++d.off_frames;
        d.off_flagged += s.lost[f] ? 1 : 0;
      } else if (worst <= TrackFigures::kLossGoodDeg) {
        ++d.good_frames;
        d.good_flagged += s.lost[f] ? 1 : 0;
      }
    }
    t.loss_detection = d;
  }
  t.constraint_deviation_mm =
      compute_stats(std::vector<double>(s.constraint_deviation_mm.begin() + std::min(1, n_frames), s.constraint_deviation_mm.end()));

  add_truth_figures(mechanism, track, gt, ground_plane, t);
  add_extra_figures(info, t);
  return t;
}

std::optional<double> deviation_ratio(const TrackFigures& soft, const TrackFigures& off) {
  if (soft.evaluated_frames == 0 || off.evaluated_frames == 0) return std::nullopt;
  const double s = soft.constraint_deviation_mm.mean, o = off.constraint_deviation_mm.mean;
  if (s > 0.0) return o / s;
  return o > 0.0 ? std::numeric_limits<double>::infinity() : 1.0;
}

std::vector<GateCheck> check_gates(const Report& report, const GateThresholds& gates) {
  std::vector<GateCheck> out;
  const TrackFigures& t = report.track;
  const std::string no_gt = "not measured: the sequence has no gt.json";
  const auto add = [&out](const std::string& figure, const std::string& key, bool at_least, double limit,
                          std::optional<double> value, const std::string& why) {
    GateCheck c;
    c.figure = figure;
    c.threshold = key;
    c.at_least = at_least;
    c.limit = limit;
    c.value = value;
    if (!value) c.missing_why = why;
    c.pass = value && (at_least ? *value >= limit : *value <= limit);
    out.push_back(c);
  };
  const auto rms = [](const std::optional<RmsMax>& e) { return e ? std::optional<double>(e->rms) : std::nullopt; };
  const auto max = [](const std::optional<RmsMax>& e) { return e ? std::optional<double>(e->max) : std::nullopt; };
  const bool measured_frames = t.evaluated_frames > 0;
  const std::string no_frames = "not measured: the track has no frame after frame 0";
  const std::string why_joint = !t.has_ground_truth ? no_gt : (measured_frames ? "not measured: the model has no such joint" : no_frames);
  if (gates.joint_angle_rms_deg)
    add("joint_angle_error_deg.rms", "joint_angle_rms_deg", false, *gates.joint_angle_rms_deg, rms(t.joint_angle_error_deg), why_joint);
  if (gates.joint_angle_max_deg)
    add("joint_angle_error_deg.max", "joint_angle_max_deg", false, *gates.joint_angle_max_deg, max(t.joint_angle_error_deg), why_joint);
  if (gates.joint_offset_rms_mm)
    add("joint_offset_error_mm.rms", "joint_offset_rms_mm", false, *gates.joint_offset_rms_mm, rms(t.joint_offset_error_mm), why_joint);
  if (gates.base_translation_rms_mm)
    add("base_translation_error_mm.rms", "base_translation_rms_mm", false, *gates.base_translation_rms_mm,
        rms(t.base_translation_error_mm), !t.has_ground_truth ? no_gt : no_frames);
  if (gates.base_rotation_rms_deg)
    add("base_rotation_error_deg.rms", "base_rotation_rms_deg", false, *gates.base_rotation_rms_deg,
        rms(t.base_rotation_error_deg), !t.has_ground_truth ? no_gt : no_frames);
  if (gates.constraint_deviation_mean_mm)
    add("constraint_deviation_mm.mean", "constraint_deviation_mean_mm", false, *gates.constraint_deviation_mean_mm,
        measured_frames ? std::optional<double>(t.constraint_deviation_mm.mean) : std::nullopt, no_frames);
  if (gates.soft_hard_max_deg)
    add("soft_hard_deg.max", "soft_hard_max_deg", false, *gates.soft_hard_max_deg, t.soft_hard_max_deg,
        "not measured: the track has no soft_hard_deg (track with --compare-hard)");
  if (gates.off_soft_ratio_min)
    add("off_soft_ratio", "off_soft_ratio_min", true, *gates.off_soft_ratio_min, report.off_soft_ratio,
        "not measured: needs --compare with a --constraints off track");
  if (gates.ground_plane_mean_mm)
    add("ground_plane_deviation_mm.mean", "ground_plane_mean_mm", false, *gates.ground_plane_mean_mm,
        t.ground_plane_deviation_mm ? std::optional<double>(t.ground_plane_deviation_mm->mean) : std::nullopt,
        "not measured: the scenario declares no ground_plane");
  if (gates.tracked_joint_angle_rms_deg)
    add("tracked_joint_angle_error_deg.rms", "tracked_joint_angle_rms_deg", false, *gates.tracked_joint_angle_rms_deg,
        rms(t.tracked_joint_angle_error_deg),
        t.has_ground_truth && measured_frames && t.joint_angle_error_deg ? "not measured: every evaluated frame is lost" : why_joint);
  if (gates.max_lost_frames)
    add("lost_frames", "max_lost_frames", false, *gates.max_lost_frames, static_cast<double>(t.lost_frames), "");
  if (gates.min_recovered)
    add("recovered", "min_recovered", true, *gates.min_recovered, static_cast<double>(t.recovered), "");
  const auto fraction = [](int part, int whole) -> std::optional<double> {
    return whole > 0 ? std::optional<double>(static_cast<double>(part) / whole) : std::nullopt;
  };
  const std::optional<TrackFigures::LossDetection>& d = t.loss_detection;
  if (gates.lost_flag_recall_min)
    add("lost_flag.off_5deg_flagged_fraction", "lost_flag_recall_min", true, *gates.lost_flag_recall_min,
        d ? fraction(d->off_flagged, d->off_frames) : std::nullopt,
        "not measured: no frame is off by > 5 deg (or no ground truth)");
  if (gates.lost_flag_false_alarm_max)
    add("lost_flag.within_2deg_flagged_fraction", "lost_flag_false_alarm_max", false, *gates.lost_flag_false_alarm_max,
        d ? fraction(d->good_flagged, d->good_frames) : std::nullopt,
        "not measured: no frame is within 2 deg (or no ground truth)");
  return out;
}

nlohmann::ordered_json report_to_json(const Report& report) {
  nlohmann::ordered_json j;
  j["format"] = kReportFormat;
  const nlohmann::ordered_json figures = figures_json(report.track);
  for (auto it = figures.begin(); it != figures.end(); ++it) j[it.key()] = it.value();
  if (report.compare) {
    j["compare"] = figures_json(*report.compare);
    if (report.off_soft_ratio) {
      // JSON has no infinity: an exactly satisfied soft track gives null.
      j["off_soft_ratio"] = std::isfinite(*report.off_soft_ratio) ? nlohmann::ordered_json(*report.off_soft_ratio) : nlohmann::ordered_json();
    }
  }
  if (report.gated) {
    nlohmann::ordered_json checks = nlohmann::ordered_json::array();
    bool all = true;
    for (const GateCheck& c : report.gates) {
      nlohmann::ordered_json g;
      g["figure"] = c.figure;
      g["threshold"] = c.threshold;
      g["rule"] = c.at_least ? ">=" : "<=";
      g["limit"] = c.limit;
      if (c.value && std::isfinite(*c.value)) {
        g["value"] = *c.value;
      } else {
        g["value"] = nullptr;
      }
      if (!c.missing_why.empty()) g["why"] = c.missing_why;
      g["pass"] = c.pass;
      all = all && c.pass;
      checks.push_back(g);
    }
    j["gate"] = {{"pass", all}, {"checks", checks}};
  }
  if (report.motion_px) j["ground_truth_motion_px"] = stats_json(*report.motion_px, {"median", "p95", "max"});
  return j;
}

std::string report_summary(const Report& report) {
  std::ostringstream o;
  const auto block = [&o](const std::string& title, const TrackFigures& t) {
    o << title << ": " << t.frames << " frames (" << t.evaluated_frames << " evaluated, frame 0 given), " << t.lost_frames
      << " lost, " << t.recovered << " recovered" << (t.has_ground_truth ? "" : ", no ground truth") << "\n";
    if (t.loss_detection) {
      const TrackFigures::LossDetection& d = *t.loss_detection;
      o << "  lost flag             " << d.off_flagged << " of " << d.off_frames << " frames off by > 5 deg flagged, "
        << d.good_flagged << " of " << d.good_frames << " within 2 deg flagged";
      if (d.out_of_view_frames > 0 || d.base_off_frames > 0) {
        o << " (the first count includes ";
        if (d.out_of_view_frames > 0)
          o << d.out_of_view_frames << " frames out of view, " << d.out_of_view_flagged << " flagged"
            << (d.base_off_frames > 0 ? "; " : "");
        if (d.base_off_frames > 0)
          o << d.base_off_frames << " frames off by the base alone (> " << TrackFigures::kLossOffBaseMm << " mm or "
            << TrackFigures::kLossOffBaseDeg << " deg), " << d.base_off_flagged << " flagged";
        o << ")";
      }
      o << "\n";
    }
    if (t.joint_angle_error_deg) {
      o << "  joint angle error     rms " << fmt("%8.4f", t.joint_angle_error_deg->rms) << " deg   max "
        << fmt("%8.4f", t.joint_angle_error_deg->max) << " deg\n";
      if (t.tracked_joint_angle_error_deg && t.lost_frames > 0) {
        o << "    not lost            rms " << fmt("%8.4f", t.tracked_joint_angle_error_deg->rms) << " deg   max "
          << fmt("%8.4f", t.tracked_joint_angle_error_deg->max) << " deg\n";
      }
      for (const auto& [name, e] : t.joint_angle_per_joint_deg) {
        o << "    " << name << std::string(name.size() < 18 ? 18 - name.size() : 1, ' ') << "rms " << fmt("%8.4f", e.rms)
          << " deg   max " << fmt("%8.4f", e.max) << " deg\n";
      }
    }
    if (t.joint_offset_error_mm) {
      o << "  joint offset error    rms " << fmt("%8.4f", t.joint_offset_error_mm->rms) << " mm    max "
        << fmt("%8.4f", t.joint_offset_error_mm->max) << " mm\n";
    }
    if (t.base_rotation_error_deg) {
      o << "  base rotation error   rms " << fmt("%8.4f", t.base_rotation_error_deg->rms) << " deg   max "
        << fmt("%8.4f", t.base_rotation_error_deg->max) << " deg\n";
    }
    if (t.base_translation_error_mm) {
      o << "  base translation err  rms " << fmt("%8.3f", t.base_translation_error_mm->rms) << " mm    max "
        << fmt("%8.3f", t.base_translation_error_mm->max) << " mm   axis rms x/y/z "
        << fmt("%.3f", t.base_translation_axis_rms_mm[0]) << " / " << fmt("%.3f", t.base_translation_axis_rms_mm[1])
        << " / " << fmt("%.3f", t.base_translation_axis_rms_mm[2]) << " mm\n";
    }
    if (t.ground_plane_deviation_mm) {
      o << "  ground plane dev.     mean " << fmt("%7.3f", t.ground_plane_deviation_mm->mean) << " mm    max "
        << fmt("%8.3f", t.ground_plane_deviation_mm->max) << " mm\n";
    }
    o << "  constraint deviation  mean " << fmt("%9.6f", t.constraint_deviation_mm.mean) << " mm  max "
      << fmt("%9.6f", t.constraint_deviation_mm.max) << " mm (recomputed from the states)\n";
    if (t.soft_hard_max_deg) o << "  soft vs hard          max " << fmt("%9.6f", *t.soft_hard_max_deg) << " deg\n";
    if (t.silhouette_iou) {
      o << "  silhouette IoU        mean " << fmt("%6.3f", t.silhouette_iou->mean) << "   min "
        << fmt("%6.3f", t.silhouette_iou->min) << "\n";
    }
    if (t.confidence) {
      o << "  confidence            mean " << fmt("%6.3f", t.confidence->mean) << "   min " << fmt("%6.3f", t.confidence->min)
        << "   (lost below 0.5)\n";
    }
    if (t.residual_px) {
      o << "  residual              mean " << fmt("%6.3f", t.residual_px->mean) << " px   max " << fmt("%6.3f", t.residual_px->max)
        << " px\n";
    }
    if (t.timing_ms) {
      o << "  time per frame        median " << fmt("%.2f", t.timing_ms->median) << " ms (" << fmt("%.1f", t.timing_ms->median > 0 ? 1000.0 / t.timing_ms->median : 0.0)
        << " fps)   p95 " << fmt("%.2f", t.timing_ms->p95) << " ms\n";
    }
  };
  block("track", report.track);
  if (report.motion_px) {
    o << "  truth's image motion  median " << fmt("%.1f", report.motion_px->median) << " px   max "
      << fmt("%.1f", report.motion_px->max) << " px per frame (largest shift of a tracked link's vertex)\n";
  }
  if (report.compare) {
    block("compare", *report.compare);
    if (report.off_soft_ratio) {
      o << "constraint deviation compare / track (off / soft, fig. 4): " << fmt("%.1f", *report.off_soft_ratio) << "x\n";
    }
  }
  if (report.gated) {
    o << "gates:\n";
    for (const GateCheck& c : report.gates) {
      o << "  " << (c.pass ? "PASS " : "MISS ") << c.figure << std::string(c.figure.size() < 32 ? 32 - c.figure.size() : 1, ' ');
      if (c.value) {
        o << fmt("%12.6g", *c.value);
      } else {
        o << "           -";
      }
      o << (c.at_least ? " >= " : " <= ") << fmt("%g", c.limit) << "  (" << c.threshold << ")";
      if (!c.missing_why.empty()) o << "  " << c.missing_why;
      o << "\n";
    }
  }
  return o.str();
}

EvalInputs load_eval_inputs(const EvalOptions& options) {
  EvalInputs in;
  const std::filesystem::path scenario_path = options.sequence / "scenario.json";
  if (!std::filesystem::is_directory(options.sequence)) {
    throw InputError(options.sequence.string() + ": expected a sequence directory");
  }
  // The ground truth of an unfinished synth run may claim frames it never wrote.
  check_sequence_complete(options.sequence);
  if (std::filesystem::exists(scenario_path)) {
    in.scenario = load_scenario(scenario_path);
    in.has_scenario = true;
  }
  if (!options.model.empty()) {
    in.mechanism = load_mechanism(options.model).mechanism;
  } else if (in.has_scenario) {
    in.mechanism = in.scenario.mechanism;
  } else {
    throw InputError(scenario_path.string() + ": not found; without it pass the model with --model FILE");
  }
  in.track = read_state_file(options.track);
  check_state_matches(in.mechanism, in.track, options.track);
  const std::filesystem::path gt_path = options.sequence / "gt.json";
  if (std::filesystem::exists(gt_path)) {
    in.gt = read_state_file(gt_path);
    check_state_matches(in.mechanism, *in.gt, gt_path);
    check_same_frames(in.track, options.track, *in.gt, gt_path);
  }
  if (!options.compare.empty()) {
    in.compare = read_state_file(options.compare);
    check_state_matches(in.mechanism, *in.compare, options.compare);
    check_same_frames(*in.compare, options.compare, in.track, options.track);
  }
  return in;
}

namespace {

/// Calls visit(k, p) for the strided mesh vertices p (in link k's frame) of
/// every tracked link k that frames `a` and `b` both place. At most
/// kMaxVertices vertices a link (evenly strided): enough for the largest
/// shift and for the view, quick on a long sequence of a dense scan.
template <class Visit>
void for_each_tracked_vertex(const Scenario& scenario, const StateFrame& a, const StateFrame& b, Visit&& visit) {
  constexpr std::size_t kMaxVertices = 4000;
  const Mechanism& mech = scenario.mechanism;
  for (int k = 0; k < mech.num_links() && k < static_cast<int>(scenario.link_meshes.size()); ++k) {
    if (mech.links[k].role != LinkRole::kTracked) continue;
    const std::vector<Eigen::Vector3f>& v = scenario.link_meshes[k].positions;
    if (v.empty() || k >= static_cast<int>(a.T_world_link.size()) || k >= static_cast<int>(b.T_world_link.size()))
      continue;
    const std::size_t stride = std::max<std::size_t>(1, v.size() / kMaxVertices);
    for (std::size_t i = 0; i < v.size(); i += stride) visit(k, v[i].cast<double>());
  }
}

}  // namespace

std::vector<double> ground_truth_motion_px(const Scenario& scenario, const StateFile& gt) {
  std::vector<double> out;
  for (std::size_t f = 1; f < gt.frames.size(); ++f) {
    const StateFrame& a = gt.frames[f - 1];
    const StateFrame& b = gt.frames[f];
    double worst = 0.0;
    for_each_tracked_vertex(scenario, a, b, [&](int k, const Vec3& p) {
      for (const CameraSpec& cs : scenario.cameras) {
        const PinholeCamera& cam = cs.camera;
        const Vec3 ca = cam.to_camera(a.T_world_link[k] * p), cb = cam.to_camera(b.T_world_link[k] * p);
        if (!(ca.z() > 1e-6 && cb.z() > 1e-6)) continue;
        worst = std::max(worst, (cam.project_camera(cb) - cam.project_camera(ca)).norm());
      }
    });
    out.push_back(worst);
  }
  return out;
}

std::vector<bool> ground_truth_in_view(const Scenario& scenario, const StateFile& gt) {
  std::vector<bool> out;
  out.reserve(gt.frames.size());
  for (const StateFrame& fr : gt.frames) {
    bool seen = false;
    for_each_tracked_vertex(scenario, fr, fr, [&](int k, const Vec3& p) {
      if (seen) return;
      for (const CameraSpec& cs : scenario.cameras) {
        const PinholeCamera& cam = cs.camera;
        const Vec3 c = cam.to_camera(fr.T_world_link[k] * p);
        if (!(c.z() > 1e-6)) continue;
        const Eigen::Vector2d uv = cam.project_camera(c);
        if (uv.x() >= -0.5 && uv.y() >= -0.5 && uv.x() < cam.width - 0.5 && uv.y() < cam.height - 0.5) {
          seen = true;
          return;
        }
      }
    });
    out.push_back(seen);
  }
  return out;
}

Report make_report(const EvalInputs& in, bool gate) {
  Report r;
  // The truth's geometry in the images: the scenario's meshes and cameras
  // placed by gt.json.
  const bool truth_in_images =
      in.has_scenario && in.gt && in.gt->links.size() == static_cast<std::size_t>(in.scenario.mechanism.num_links());
  std::vector<bool> in_view;
  if (truth_in_images) {
    const std::vector<double> motion = ground_truth_motion_px(in.scenario, *in.gt);
    if (!motion.empty()) r.motion_px = compute_stats(motion);
    in_view = ground_truth_in_view(in.scenario, *in.gt);
  }
  std::optional<GroundPlane> plane;
  if (in.has_scenario) plane = in.scenario.ground_plane;
  const StateFile* gt = in.gt ? &*in.gt : nullptr;
  const std::vector<bool>* view = in_view.empty() ? nullptr : &in_view;
  r.track = evaluate_track(in.mechanism, in.track, gt, plane, view);
  if (in.compare) {
    r.compare = evaluate_track(in.mechanism, *in.compare, gt, plane, view);
    r.off_soft_ratio = deviation_ratio(r.track, *r.compare);
  }
  if (gate) {
    r.gated = true;
    r.gates = check_gates(r, in.scenario.gates);
  }
  return r;
}

void write_report(const Report& report, const std::filesystem::path& path) {
  write_text_atomic(path, report_to_json(report).dump(2) + "\n");
}

}  // namespace lct::eval
