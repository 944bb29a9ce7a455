/// `lctrack track --sequence DIR --out DIR [--model FILE] [--constraints
/// soft|hard|off] [--weight W] [--compare-hard] [--debug-dir DIR]
/// [--threads N] [--outer-iterations N] [--seg-iterations N]`: tracks a sequence (tracker/tracker.hpp track_sequence)
/// and writes OUT/track.json. A progress line on stderr when it is a
/// terminal; a one-line summary on stdout.
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <memory>

#include "apps/commands.hpp"
#include "core/error.hpp"
#include "tracker/tracker.hpp"

namespace lct::app {
namespace {

struct TrackCliOptions {
  std::string sequence, out, model, constraints, debug_dir;
  double weight = 0.0;
  bool weight_given = false;
  bool compare_hard = false;
  int threads = 1;
  int outer_iterations = 0;  // 0: the scenario's
  int seg_iterations = 0;    // 0: the scenario's
};

ConstraintMode parse_mode(const std::string& s) {
  const std::optional<ConstraintMode> mode = constraint_mode_from_name(s);
  if (!mode) throw InputError("--constraints: expected soft, hard or off, got '" + s + "'");
  return *mode;
}

int run_track(const TrackCliOptions& opt) {
  TrackRunOptions run;
  run.sequence.dir = opt.sequence;
  run.sequence.model = opt.model;
  run.sequence.prefetch_threads = opt.threads;
  run.sequence.prefetch_depth = std::max(4, 2 * opt.threads);
  run.out_dir = opt.out;
  if (!opt.constraints.empty()) run.constraints = parse_mode(opt.constraints);
  if (opt.weight_given) {
    if (!(opt.weight > 0.0)) throw InputError("--weight: expected w > 0, got " + std::to_string(opt.weight));
    run.constraint_weight = opt.weight;
  }
  run.compare_hard = opt.compare_hard;
  run.debug_dir = opt.debug_dir;
  run.adjust = [&opt](TrackerOptions& o) {
    if (opt.outer_iterations > 0) o.outer_iterations = opt.outer_iterations;
    if (opt.seg_iterations > 0) o.stage.segmentation.iterations = opt.seg_iterations;
  };
  const bool tty = isatty(STDERR_FILENO) != 0;
  if (tty) {
    run.progress = [](int done, int total, double time_ms) {
      std::fprintf(stderr, "\rlctrack track: frame %d/%d, %.1f ms (%.1f fps)   ", done, total, time_ms,
                   time_ms > 0 ? 1000.0 / time_ms : 0.0);
      if (done == total) std::fprintf(stderr, "\n");
      std::fflush(stderr);
    };
  }
  const TrackRunSummary s = track_sequence(run);
  const double fps = s.median_time_ms > 0 ? 1000.0 / s.median_time_ms : 0.0;
  std::printf(
      "tracked %d frames, %d lost, median time_ms %.2f (%.1f fps; render %.2f, segment %.2f, correspond %.2f, "
      "solve %.2f, undistort %.2f; CPU %.2f ms tracking thread + image workers; decode %.2f ms/frame off the tracking thread) -> %s\n",
      s.frames, s.lost_frames, s.median_time_ms, fps, s.median_split.render_ms, s.median_split.segment_ms,
      s.median_split.correspond_ms, s.median_split.solve_ms, s.median_split.undistort_ms, s.median_cpu_ms,
      s.decode_ms_per_frame,
      (run.out_dir / "track.json").string().c_str());
  return kExitOk;
}

std::function<int()> setup_track(CLI::App& app) {
  auto opt = std::make_shared<TrackCliOptions>();
  CLI::App* sub = app.add_subcommand("track", "Track a sequence: level-set silhouettes + constrained chain solve -> track.json");
  sub->add_option("--sequence", opt->sequence, "sequence directory (calib.yaml or intrinsics.yml+extrinsics.yml, init.json, cam0/, cam1/)")->required();
  sub->add_option("--out", opt->out, "output directory (track.json)")->required();
  sub->add_option("--model", opt->model, "tracking model: a mechanism file or a scenario file (default DIR/scenario.json)");
  sub->add_option("--constraints", opt->constraints, "constraint rows: soft (default, the scenario's), hard or off");
  sub->add_option("--weight", opt->weight, "constraint weight w (default: the scenario's)")->each([opt](const std::string&) { opt->weight_given = true; });
  sub->add_flag("--compare-hard", opt->compare_hard, "also solve each frame in hard mode and record soft_hard_deg");
  sub->add_option("--debug-dir", opt->debug_dir, "write overlay and Φ heat-map PNGs per frame and camera");
  sub->add_option("--threads", opt->threads, "PNG decoding threads (prefetch)")->check(CLI::PositiveNumber);
  sub->add_option("--outer-iterations", opt->outer_iterations, "render-segment-correspond-solve rounds per frame (default: the scenario's)")->check(CLI::PositiveNumber);
  sub->add_option("--seg-iterations", opt->seg_iterations, "level-set steps per segmentation (default: the scenario's)")->check(CLI::PositiveNumber);
  return [opt] { return run_track(*opt); };
}

}  // namespace
}  // namespace lct::app

LCTRACK_REGISTER_COMMAND("track", lct::app::setup_track);
