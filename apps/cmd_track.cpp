/// `lctrack track --sequence DIR --out DIR [--model FILE] [--init FILE] [--calib-unit m|mm] [--profile paper|fast] [--constraints
/// soft|hard|off] [--modalities LIST] [--weight W] [--compare-hard] [--debug-dir DIR]
/// [--threads N] [--decode-threads N] [--outer-iterations N]
/// [--seg-iterations N] [--set KEY=VALUE ...]`: tracks a sequence
/// (tracker/tracker.hpp track_sequence) and writes OUT/track.json. Every
/// flag is an override of the scenario's "tracker" object, read by the one
/// parser of the tracker options (scenarios/tracker_options.hpp). A progress
/// line on stderr when it is a terminal; a one-line summary on stdout.

#include <cstdio>
#include <iostream>
#include <memory>

#include "apps/commands.hpp"
#include "apps/progress_line.hpp"
#include "core/error.hpp"
#include "scenarios/calib_io.hpp"
#include "scenarios/input_limits.hpp"
#include "scenarios/json_read.hpp"
#include "tracker/tracker.hpp"

namespace lct::app {
namespace {

struct TrackCliOptions {
  std::string sequence, out, model, init, constraints, debug_dir, modalities, calib_unit;
  std::string profile = "paper";
  double weight = 0.0;
  bool weight_given = false;
  bool compare_hard = false;
  int threads = 0;         // 0: the scenario's tracker.threads
  int decode_threads = 1;
  int outer_iterations = 0;  // 0: the scenario's
  int seg_iterations = 0;    // 0: the scenario's
  std::vector<std::string> set;  // KEY=VALUE, KEY a JSON path below "tracker"
};

/// Puts `value` at the dotted JSON path `key` ("segmentation.window_px") of `patch`.
void put_path(nlohmann::json& patch, const std::string& key, nlohmann::json value, const std::string& flag) {
  nlohmann::json* node = &patch;
  std::size_t start = 0;
  for (;;) {
    const std::size_t dot = key.find('.', start);
    const std::string part = key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (part.empty()) throw InputError(flag + ": expected KEY=VALUE with KEY a dotted path such as segmentation.iterations, got '" + key + "'");
    if (dot == std::string::npos) {
      (*node)[part] = std::move(value);
      return;
    }
    nlohmann::json& child = (*node)[part];
    if (!child.is_object()) child = nlohmann::json::object();
    node = &child;
    start = dot + 1;
  }
}

/// The command line's flags as a "tracker" object over the scenario's.
nlohmann::json overrides_of(const TrackCliOptions& opt) {
  nlohmann::json patch = nlohmann::json::object();
  if (!opt.constraints.empty()) patch["constraints"] = opt.constraints;
  if (!opt.modalities.empty()) {
    nlohmann::json list = nlohmann::json::array();
    std::size_t start = 0;
    for (;;) {
      const std::size_t comma = opt.modalities.find(',', start);
      const std::string name = opt.modalities.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      if (name.empty())
        throw InputError("--modalities: expected modality names separated by commas (e.g. silhouette,depth), got '" +
                         opt.modalities + "'");
      list.push_back(name);
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    patch["modalities"] = list;
  }
  if (opt.weight_given) patch["constraint_weight"] = opt.weight;
  if (opt.compare_hard) patch["compare_hard"] = true;
  if (opt.threads > 0) patch["threads"] = opt.threads;
  if (opt.outer_iterations > 0) patch["outer_iterations"] = opt.outer_iterations;
  if (opt.seg_iterations > 0) put_path(patch, "segmentation.iterations", opt.seg_iterations, "--seg-iterations");
  for (const std::string& kv : opt.set) {
    const std::size_t eq = kv.find('=');
    if (eq == std::string::npos || eq == 0)
      throw InputError("--set: expected KEY=VALUE (e.g. segmentation.iterations=12), got '" + kv + "'");
    const std::string value_text = kv.substr(eq + 1);
    // A value is JSON (12, 0.5, true, "huber", ["silhouette"]); a bare word is a string.
    json_read::check_nesting(value_text, "--set " + kv.substr(0, eq));
    nlohmann::json value = nlohmann::json::parse(value_text, nullptr, false);
    if (value.is_discarded()) value = value_text;
    put_path(patch, kv.substr(0, eq), std::move(value), "--set");
  }
  return patch;
}

std::string join_names(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ",") + n;
  return out;
}

int run_track(const TrackCliOptions& opt) {
  if (opt.decode_threads > limits::kMaxThreads) {
    throw InputError("--decode-threads: expected 1.." + std::to_string(limits::kMaxThreads) + " threads, got " +
                     std::to_string(opt.decode_threads));
  }
  TrackRunOptions run;
  run.sequence.dir = opt.sequence;
  run.sequence.model = opt.model;
  run.sequence.init = opt.init;
  if (!opt.calib_unit.empty()) run.sequence.calib_unit = parse_calib_unit(opt.calib_unit, "--calib-unit");
  run.sequence.prefetch_threads = opt.decode_threads;
  run.sequence.prefetch_depth = std::max(4, 2 * opt.decode_threads);
  run.out_dir = opt.out;
  const std::optional<TrackProfile> profile = track_profile_from_name(opt.profile);
  if (!profile) throw InputError("--profile: expected " + track_profile_choices() + ", got '" + opt.profile + "'");
  run.profile = *profile;
  run.overrides = overrides_of(opt);
  run.overrides_source = "command line";
  run.debug_dir = opt.debug_dir;
  run.warning = [](const std::string& w) { std::cerr << "lctrack track: warning: " << w << "\n"; };
  ProgressLine line;
  if (line.enabled()) {
    run.progress = [&line](int done, int total, double time_ms) {
      line.show("lctrack track: frame %d/%d, %.1f ms (%.1f fps)", done, total, time_ms, time_ms > 0 ? 1000.0 / time_ms : 0.0);
    };
  }
  const TrackRunSummary s = track_sequence(run);
  line.finish();
  const double fps = s.median_time_ms > 0 ? 1000.0 / s.median_time_ms : 0.0;
  std::printf(
      "tracked %d frames, %d lost, %d recovered, median time_ms %.2f (%.1f fps; render %.2f, segment %.2f, correspond %.2f, "
      "solve %.2f, undistort %.2f; cpu_ms mean %.2f, median %.2f; decode %.2f ms/frame, %.2f ms CPU, off the tracking thread; "
      "modalities %s) -> %s\n",
      s.frames, s.lost_frames, s.recovered, s.median_time_ms, fps, s.median_split.render_ms, s.median_split.segment_ms,
      s.median_split.correspond_ms, s.median_split.solve_ms, s.median_split.undistort_ms, s.mean_cpu_ms, s.median_cpu_ms,
      s.decode_ms_per_frame, s.decode_cpu_ms_per_frame, join_names(s.modalities).c_str(),
      (run.out_dir / "track.json").string().c_str());
  return kExitOk;
}

std::function<int()> setup_track(CLI::App& app) {
  auto opt = std::make_shared<TrackCliOptions>();
  CLI::App* sub = app.add_subcommand("track", "Track a sequence: level-set silhouettes + constrained chain solve -> track.json");
  sub->footer(
      "Tracker options: every option is a key of the \"tracker\" object of the sequence's scenario.json\n"
      "(or of the --model scenario file); scenarios/README.md lists them with their defaults and units.\n"
      "The flags above and --set override that object, e.g.\n"
      "  --set segmentation.iterations=12 --set correspondences.robust=tukey --set solver.max_iterations=20\n"
      "Errors name the file (or the command line) and the JSON path, e.g. tracker.segmentation.window_px.");
  sub->add_option("--sequence", opt->sequence, "sequence directory (calib.yaml or intrinsics.yml+extrinsics.yml, init.json, cam0/, cam1/)")->required();
  sub->add_option("--out", opt->out, "output directory (track.json)")->required();
  sub->add_option("--model", opt->model,
                  "tracking model: a mechanism file, a recording model (lctrack-model/1: mechanism + tracker options) "
                  "or a scenario file (default DIR/scenario.json)");
  sub->add_option("--init", opt->init,
                  "frame 0's start instead of DIR/init.json (lctrack-init/1: the base and any of the joints, or a state file)");
  sub->add_option("--calib-unit", opt->calib_unit,
                  "unit of a stereo_calib recording's extrinsics.yml T: m (default) or mm (a target's square size in mm)");
  sub->add_option("--profile", opt->profile,
                  "paper (default: the scenario's options, level-set silhouettes) or fast (correspondence lines on colour "
                  "histograms instead of the level set; README \"Profiles\")")
      ->capture_default_str();
  sub->add_option("--constraints", opt->constraints, "tracker.constraints: soft (the paper), hard or off");
  sub->add_option("--modalities", opt->modalities,
                  "tracker.modalities: comma-separated, e.g. silhouette,depth (default: silhouette, or with depthN/ silhouette,region,depth; with --profile fast: region, or region,depth)");
  sub->add_option("--weight", opt->weight, "tracker.constraint_weight: constraint weight w > 0")->each([opt](const std::string&) { opt->weight_given = true; });
  sub->add_flag("--compare-hard", opt->compare_hard, "tracker.compare_hard: also solve each frame in hard mode and record soft_hard_deg");
  sub->add_option("--debug-dir", opt->debug_dir,
                  "write debug PNGs per frame and camera: overlay and Φ heat map (silhouette), region_c* (the "
                  "region modality's lines), depth_c* (the depth pairs)");
  sub->add_option("--threads", opt->threads, "tracker.threads: threads of the tracking work (cameras in parallel)")->check(CLI::PositiveNumber);
  sub->add_option("--decode-threads", opt->decode_threads, "PNG decoding threads (prefetch, off the tracking thread)")->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--outer-iterations", opt->outer_iterations, "tracker.outer_iterations: render-observe-solve rounds per frame")->check(CLI::PositiveNumber);
  sub->add_option("--seg-iterations", opt->seg_iterations, "tracker.segmentation.iterations: level-set steps per segmentation of a start from far (frame 0, coarse levels, searches)")->check(CLI::PositiveNumber);
  sub->add_option("--set", opt->set, "KEY=VALUE: set any tracker option (KEY a JSON path below \"tracker\", VALUE JSON); repeatable");
  return [opt] { return run_track(*opt); };
}

}  // namespace
}  // namespace lct::app

LCTRACK_REGISTER_COMMAND("track", lct::app::setup_track);
