/// `lctrack demo [--out DIR]`: the whole pipeline on a short piston sequence,
/// in-process: synth (ground truth, cluttered background, noise) -> track
/// (soft constraints with --compare-hard, debug overlays) -> track with the
/// constraints off (the paper's fig. 4 baseline) -> eval with the scenario's
/// gates and the plots. Prints the summary and where everything is.

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "apps/commands.hpp"
#include "apps/progress_line.hpp"
#include "core/error.hpp"
#include "core/stopwatch.hpp"
#include "scenarios/scenario.hpp"
#include "synth/synthesizer.hpp"
#include "eval/figures.hpp"
#include "eval/report.hpp"
#include "tracker/tracker.hpp"

namespace lct::app {
namespace {

namespace fs = std::filesystem;

struct DemoOptions {
  std::string out = "demo-out";
  std::string scenario;
  int frames = 100;
  int width = 320, height = 240;
};

/// scenarios/piston/scenario.json from the working directory, else from an
/// install (BINDIR/lctrack -> DATADIR/lctrack/scenarios), else from the
/// source tree this executable was built from.
fs::path find_piston_scenario() {
  const fs::path rel = fs::path("scenarios") / "piston" / "scenario.json";
  std::vector<fs::path> tried = {rel};
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) tried.push_back((exe.parent_path() / LCTRACK_DATA_FROM_BIN / rel).lexically_normal());
  tried.push_back(fs::path(LCTRACK_SOURCE_DIR) / rel);
  std::string list;
  for (const fs::path& p : tried) {
    if (fs::exists(p, ec)) return p;
    list += (list.empty() ? "" : ", ") + p.string();
  }
  throw InputError("demo: the piston scenario is not at " + list + "; pass --scenario FILE");
}


TrackRunSummary run_track(const fs::path& sequence, const fs::path& out, ConstraintMode mode, bool compare_hard,
                          const fs::path& debug_dir, const char* what) {
  TrackRunOptions run;
  run.sequence.dir = sequence;
  run.out_dir = out;
  run.overrides = {{"constraints", constraint_mode_name(mode)}, {"compare_hard", compare_hard}};
  run.overrides_source = "lctrack demo";
  run.debug_dir = debug_dir;
  ProgressLine line;
  if (line.enabled()) run.progress = [&line, what](int done, int total, double) { line.show("  %s: frame %d/%d", what, done, total); };
  return track_sequence(run);
}

int run_demo(const DemoOptions& opt) {
  const auto t_start = std::chrono::steady_clock::now();
  const fs::path out = opt.out;
  const fs::path scenario_path = opt.scenario.empty() ? find_piston_scenario() : fs::path(opt.scenario);
  const fs::path seq = out / "sequence", soft_dir = out / "track-soft", off_dir = out / "track-off";
  const fs::path debug = out / "debug", plots = out / "plots", report_path = out / "report.json";

  Scenario scenario = load_scenario(scenario_path);
  synth::SynthOverrides o;
  o.frames = opt.frames;
  o.width = opt.width;
  o.height = opt.height;
  o.background = Background::kClutter;
  synth::apply_overrides(scenario, o);
  std::cout << "lctrack demo: " << scenario.name << " (" << scenario_path.string() << "), " << opt.frames << " frames at "
            << opt.width << "x" << opt.height << ", cluttered background -> " << out.string() << "\n";

  synth::SynthOptions so;
  so.out = seq;
  so.force = true;
  const synth::SynthSummary ss = synth::synthesize(scenario, so, {});
  std::cout << "1/4 synth  " << ss.one_line() << "\n";

  auto t0 = std::chrono::steady_clock::now();
  const TrackRunSummary soft = run_track(seq, soft_dir, ConstraintMode::kSoft, true, debug, "track soft");
  std::printf("2/4 track  soft constraints + compare-hard: %d frames, %d lost, median %.1f ms/frame (%.1f s)\n", soft.frames,
              soft.lost_frames, soft.median_time_ms, seconds_since(t0));
  t0 = std::chrono::steady_clock::now();
  const TrackRunSummary off = run_track(seq, off_dir, ConstraintMode::kOff, false, {}, "track off");
  std::printf("3/4 track  constraints off (fig. 4 baseline): %d frames, %d lost, median %.1f ms/frame (%.1f s)\n", off.frames,
              off.lost_frames, off.median_time_ms, seconds_since(t0));

  t0 = std::chrono::steady_clock::now();
  eval::EvalOptions eo;
  eo.sequence = seq;
  eo.track = soft_dir / "track.json";
  eo.compare = off_dir / "track.json";
  const eval::EvalInputs inputs = eval::load_eval_inputs(eo);
  const eval::Report report = eval::make_report(inputs, /*gate=*/true);
  eval::write_report(report, report_path);
  const auto written = eval::write_figures(report, inputs.mechanism, plots, "soft", "off");
  std::printf("4/4 eval   report and %zu plots (%.1f s)\n\n", written.size(), seconds_since(t0));

  std::cout << eval::report_summary(report) << "\n";
  std::cout << "report:       " << report_path.string() << "\n";
  std::cout << "plots:        " << plots.string() << "/ (";
  for (std::size_t i = 0; i < written.size(); ++i) std::cout << (i ? ", " : "") << written[i].filename().string();
  std::cout << ")\n";
  std::cout << "debug images: " << debug.string() << "/ (overlays and level-set heat maps per frame and camera)\n";
  std::cout << "sequence:     " << seq.string() << "/ (cam0/, cam1/, gt.json)   tracks: " << (soft_dir / "track.json").string()
            << ", " << (off_dir / "track.json").string() << "\n";
  std::printf("demo took %.1f s\n", seconds_since(t_start));
  return kExitOk;
}

std::function<int()> setup_demo(CLI::App& app) {
  auto opt = std::make_shared<DemoOptions>();
  CLI::App* sub = app.add_subcommand("demo", "Synthesise, track and evaluate a short piston sequence (about a minute)");
  sub->add_option("--out", opt->out, "output directory (default demo-out)");
  sub->add_option("--scenario", opt->scenario, "scenario file (default scenarios/piston/scenario.json)");
  sub->add_option("--frames", opt->frames, "number of frames (default 100)")->check(CLI::Range(2, 100000));
  return [opt] { return run_demo(*opt); };
}

}  // namespace
}  // namespace lct::app

LCTRACK_REGISTER_COMMAND("demo", lct::app::setup_demo);
