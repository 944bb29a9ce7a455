// The tracking loop end to end on piston sequences rendered from the
// scenario's ground truth: crank accuracy, constraint deviation soft vs off,
// soft vs hard, an object leaving the view.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <sstream>

#include "core/constraints.hpp"
#include "synth/synthesizer.hpp"
#include "tests/tracker/test_sequences.hpp"
#include "tracker/tracker.hpp"

namespace lct {
namespace {

void write_text(const std::filesystem::path& path, const std::string& text) { std::ofstream(path) << text; }

struct Run {
  TrackRunSummary summary;
  double crank_rms_deg = 0.0;
  double crank_max_deg = 0.0;
  double frame0_err_deg = 0.0;
  double deviation_mean_mm = 0.0;
  double soft_hard_max_deg = 0.0;
};

/// The pantograph-free preset at 640x480, `frames` long, synthesised into
/// the scratch folder `name`; `plain`: on a plain background without
/// distractors (else the preset's clutter).
struct PantographFree {
  Scenario sc;
  std::filesystem::path dir;
  StateFile truth;
};
PantographFree pantograph_free_640(const std::string& name, int frames, bool plain) {
  PantographFree out;
  out.sc = load_scenario(std::filesystem::path(LCTRACK_SOURCE_DIR) / "scenarios/pantograph/scenario.json",
                         "pantograph-free");
  synth::SynthOverrides o;
  o.frames = frames;
  o.width = 640;
  o.height = 480;
  if (plain) {
    o.background = Background::kPlain;
    o.distractors = 0;
  }
  synth::apply_overrides(out.sc, o);
  synth::SynthOptions so;
  so.out = test::scratch(name);
  synth::synthesize(out.sc, so);
  out.dir = so.out;
  out.truth = read_state_file(so.out / "gt.json");
  return out;
}

/// `frames` frames of the truth of the piston at width x height (the test
/// render: plain background, noise 3), written into the scratch folder `name`.
struct PistonSequence {
  Scenario sc;
  std::filesystem::path dir;
  std::vector<State> truth;
  int crank = -1;  ///< the crank's joint index
};
PistonSequence piston_sequence(const std::string& name, int frames, int width = 320, int height = 240) {
  PistonSequence out;
  out.sc = test::piston_scenario(width, height);
  out.dir = test::scratch(name);
  test::SequenceSpec spec;
  spec.frames = frames;
  out.truth = test::write_sequence(out.dir, out.sc, spec);
  out.crank = out.sc.mechanism_model().joint_index("crank");
  REQUIRE(out.crank >= 0);
  return out;
}

Run track(const std::filesystem::path& dir, const std::vector<State>& truth, std::optional<ConstraintMode> mode,
          bool compare_hard) {
  TrackRunOptions opt;
  opt.sequence.dir = dir;
  opt.sequence.prefetch_threads = 2;
  opt.out_dir = dir / "out";
  if (mode) opt.overrides["constraints"] = constraint_mode_name(*mode);
  opt.overrides["compare_hard"] = compare_hard;
  Run r;
  r.summary = track_sequence(opt);
  const StateFile back = read_state_file(dir / "out" / "track.json");
  REQUIRE(back.frames.size() == truth.size());
  const Scenario sc = load_scenario(dir / "scenario.json");
  const int crank = sc.mechanism_model().joint_index("crank");
  REQUIRE(crank >= 0);
  double sum2 = 0.0, dev = 0.0;
  ChainData data = make_chain_data(sc.mechanism);
  for (std::size_t f = 0; f < truth.size(); ++f) {
    const State s = to_state(back.frames[f]);
    const double e = test::wrap_deg(s.theta[crank] - truth[f].theta[crank]);
    if (f == 0) r.frame0_err_deg = std::abs(e);
    if (f > 0) {
      sum2 += e * e;
      r.crank_max_deg = std::max(r.crank_max_deg, std::abs(e));
      forward_kinematics(sc.mechanism, s, data);
      dev += constraint_deviation(sc.mechanism, data);  // recomputed, not the file's number
    }
    if (compare_hard) r.soft_hard_max_deg = std::max(r.soft_hard_max_deg, *back.frames[f].extras.number("soft_hard_deg"));
  }
  const double n = static_cast<double>(truth.size() - 1);
  r.crank_rms_deg = std::sqrt(sum2 / n);
  r.deviation_mean_mm = 1e3 * dev / n;
  return r;
}

TEST_CASE("piston at 320x240: crank within 1 deg, soft constraints hold, off deviates 10x more, soft ~ hard",
          "[tracker][tracking]") {
  const Scenario sc = test::piston_scenario(320, 240);
  const auto dir = test::scratch("piston_accuracy");
  // A hand-written start: the crank 3 degrees off, the rest of the chain
  // left where it was (constraints violated).
  const std::vector<State> truth = test::write_sequence(dir, sc, test::crank_off_spec(30, 3.0));

  const Run soft = track(dir, truth, std::nullopt, true);
  const Run off = track(dir, truth, ConstraintMode::kOff, false);
  INFO("soft: crank rms " << soft.crank_rms_deg << " deg, max " << soft.crank_max_deg << ", frame 0 "
                          << soft.frame0_err_deg << ", deviation mean " << soft.deviation_mean_mm
                          << " mm, soft-hard " << soft.soft_hard_max_deg << " deg, lost " << soft.summary.lost_frames
                          << ", median " << soft.summary.median_time_ms << " ms");
  INFO("off: crank rms " << off.crank_rms_deg << " deg, deviation mean " << off.deviation_mean_mm << " mm");
  CHECK(soft.summary.frames == 30);
  CHECK(soft.summary.lost_frames == 0);
  CHECK(soft.frame0_err_deg < 1.0);
  CHECK(soft.crank_rms_deg < 1.0);
  CHECK(soft.deviation_mean_mm < 0.01);
  CHECK(off.deviation_mean_mm >= 10.0 * soft.deviation_mean_mm);
  CHECK(soft.soft_hard_max_deg < 0.01);
  for (const StateFrame& f : soft.summary.track.frames) {
    const auto iou = f.extras.array("silhouette_iou");
    REQUIRE(iou);
    REQUIRE(iou->size() == 2);
    CHECK((*iou)[0] > 0.8);
    CHECK((*iou)[1] > 0.8);
    CHECK(*f.extras.number("residual_px") < 2.0);
    CHECK(*f.extras.number("iterations") >= 1.0);
    const auto corr = f.extras.array("correspondences");
    REQUIRE(corr);
    CHECK((*corr)[0] > 20.0);
  }
}

bool all_finite(const StateFile& file) {
  for (const StateFrame& f : file.frames) {
    if (!f.joints.allFinite() || !f.T_world_base.matrix().allFinite() || !std::isfinite(f.constraint_deviation_m))
      return false;
    for (const auto& [key, value] : f.extras.values()) {
      if (const double* d = std::get_if<double>(&value); d && !std::isfinite(*d)) return false;
      if (const auto* v = std::get_if<std::vector<double>>(&value))
        for (double x : *v)
          if (!std::isfinite(x)) return false;
    }
  }
  return true;
}

TEST_CASE("an object leaving the view gives lost frames and valid, finite JSON", "[tracker][tracking]") {
  Scenario sc = test::piston_scenario(320, 240);
  sc.tracker.solver.fix_base = false;  // the tracker follows the base
  const auto dir = test::scratch("piston_leaving");
  test::write_sequence(dir, sc, test::leaving_spec(20));
  TrackRunOptions opt;
  opt.sequence.dir = dir;
  opt.out_dir = dir / "out";
  const TrackRunSummary s = track_sequence(opt);
  CHECK(s.frames == 20);
  CHECK(s.lost_frames >= 3);
  const StateFile back = read_state_file(dir / "out" / "track.json");  // valid JSON, validated states
  REQUIRE(back.frames.size() == 20);
  CHECK(all_finite(back));
  // Frame 1 is still; from frame 2 the base moves 12 px per frame with no
  // velocity yet to predict it. The track from the prediction is lost and
  // tracked again coarse to fine, which follows it (before that retry
  // frame 2 ended ~11 mm and ~15 deg off, and was flagged): 2 cm to the
  // side within 2 mm. The object still leaves the view, and that is lost.
  CHECK_FALSE(*back.frames[1].extras.flag("lost"));
  CHECK_FALSE(*back.frames[2].extras.flag("lost"));
  const double moved = back.frames[2].T_world_base.translation().x() - back.frames[1].T_world_base.translation().x();
  CHECK(std::abs(moved - 0.02) < 0.002);
  CHECK(*back.frames.back().extras.flag("lost"));
}

TEST_CASE("confidence: a crank that jumps 40 deg between frames is flagged lost, smooth frames are not",
          "[tracker][tracking]") {
  // The images show the crank 40 deg ahead of the scenario's motion from
  // frame 6 on; the tracker, predicting the smooth motion at full size
  // only (pyramid_levels 0: no coarse-to-fine retry), is left far off on
  // frame 6 (the contour moves ~25 px: beyond what one frame's full-size
  // rounds follow). The confidence judges that wrong state from the images
  // alone. At the defaults, the lost track is tracked again coarse to fine
  // and follows the jump.
  const Scenario sc = test::piston_scenario(320, 240);
  const auto dir = test::scratch("piston_jump");
  test::SequenceSpec spec;
  spec.frames = 8;
  const int crank = sc.mechanism_model().joint_index("crank");
  REQUIRE(crank >= 0);
  spec.image_state = [crank](const Scenario& s, int f) {
    const State st = ground_truth_state(s, f);
    if (f < 6) return st;
    VecX driving(1);
    driving[0] = st.theta[crank] + 40.0 * M_PI / 180.0;
    return assemble_from_guess(s.mechanism, s.assembly, st.T_world_base, driving, "test jump");
  };
  const std::vector<State> truth = test::write_sequence(dir, sc, spec);
  TrackRunOptions opt;
  opt.sequence.dir = dir;
  opt.out_dir = dir / "out";
  opt.overrides["pyramid_levels"] = 0;
  track_sequence(opt);
  const StateFile back = read_state_file(dir / "out" / "track.json");
  REQUIRE(back.frames.size() == 8);
  for (int f = 0; f < 8; ++f) {
    INFO("frame " << f);
    const FrameExtras& x = back.frames[f].extras;
    const double confidence = *x.number("confidence");
    CHECK(*x.flag("lost") == (confidence < 0.5));  // the flag is the confidence's verdict
    CHECK(x.array("silhouette_gap_px")->size() == 2);
    CHECK(x.array("gap_limit_px")->size() == 2);
    const double err = std::abs(test::wrap_deg(to_state(back.frames[f]).theta[crank] - truth[f].theta[crank]));
    if (f < 6) {
      CHECK(err < 2.0);
      CHECK(confidence > 0.6);
    }
    if (f == 6) {
      CHECK(err > 10.0);  // the premise: the tracker did not follow the jump
      CHECK(confidence < 0.3);
    }
  }

  // With re-detection the lost prediction of frame 6 is replaced by a
  // re-detected, confident and right state (still without the pyramid:
  // with it, the coarse-to-fine retry follows the jump before any search).
  opt.overrides["recovery"] = true;
  opt.out_dir = dir / "out-recovery";
  track_sequence(opt);
  const StateFile rec = read_state_file(dir / "out-recovery" / "track.json");
  REQUIRE(rec.frames.size() == 8);
  CHECK(*rec.frames[6].extras.flag("redetected"));
  CHECK_FALSE(*rec.frames[6].extras.flag("lost"));
  CHECK(std::abs(test::wrap_deg(to_state(rec.frames[6]).theta[crank] - truth[6].theta[crank])) < 2.0);

  // At the defaults (the pyramid, no re-detection) frame 6's lost track
  // from the prediction is tracked again coarse to fine: every frame right
  // and confident.
  opt.overrides = nlohmann::json::object();
  opt.out_dir = dir / "out-defaults";
  const TrackRunSummary s = track_sequence(opt);
  CHECK(s.lost_frames == 0);
  const StateFile def = read_state_file(dir / "out-defaults" / "track.json");
  REQUIRE(def.frames.size() == 8);
  for (int f = 0; f < 8; ++f) {
    INFO("frame " << f);
    CHECK(std::abs(test::wrap_deg(to_state(def.frames[f]).theta[crank] - truth[f].theta[crank])) < 2.0);
    CHECK_FALSE(*def.frames[f].extras.flag("redetected"));
  }
  // track.json says which frame was retried, that the retry was kept, and
  // through how many levels it went: the 320x240 pyramid has two, and the
  // piston (about 15 px wide) is resolved at both.
  CHECK(*def.frames[6].extras.flag("retried"));
  CHECK(*def.frames[6].extras.flag("retry_kept"));
  CHECK(*def.frames[6].extras.number("coarse_levels") == 2);
  CHECK_FALSE(*def.frames[5].extras.flag("retried"));
  CHECK(*def.frames[5].extras.number("coarse_levels") == 0);
}

TEST_CASE("a start that never fits: with the base fixed 2 cm off, frame 0 and every frame after it are lost",
          "[tracker][tracking]") {
  // init.json's base is 2 cm off (x) and the scenario fixes the base, so
  // no state of the joints fits the images: frame 0 is lost after its
  // search, and no frame is ever kept as a baseline for the relative gap
  // limit. The frames after frame 0 keep gaps of 0.35-0.73 px (320x240),
  // under lost_gap_px (0.8), which judged them before and flagged none
  // while the crank was up to 20 deg off (bench/loss_reproducers.sh
  // calibration base17: 6-100 deg at 640x480). They are judged by the floor.
  const PistonSequence seq = piston_sequence("piston_base_off", 6);
  const auto& dir = seq.dir;
  const auto write_init = [&](const std::string& name, double dx_m) {
    Eigen::Matrix4d base = seq.truth[0].T_world_base.matrix();
    base(0, 3) += dx_m;
    std::ostringstream init;
    init.precision(17);
    init << R"({"format": "lctrack-init/1", "mechanism": "piston", "base": {"matrix": [)";
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) init << (r + c ? ", " : "") << base(r, c);
    init << "]}, \"joints_deg\": {\"crank\": " << seq.truth[0].theta[seq.crank] * 180.0 / M_PI << "}}";
    write_text(dir / name, init.str());
    return dir / name;
  };
  const auto camera_values = [](const FrameExtras& x, const std::string& key) {
    const std::optional<std::vector<double>> v = x.array(key);
    REQUIRE(v);
    REQUIRE(v->size() == 2);
    return *v;
  };
  TrackRunOptions opt;
  opt.sequence.dir = dir;
  opt.sequence.init = write_init("init-base-off.json", 0.02);
  opt.out_dir = dir / "out";
  const TrackRunSummary s = track_sequence(opt);
  CHECK(s.lost_frames == 6);
  const StateFile back = read_state_file(dir / "out" / "track.json");
  REQUIRE(back.frames.size() == 6);
  const TrackerOptions defaults;
  const double floor_px = defaults.lost_gap_floor_mrad * 1e-3 * 300.0;  // f = 300 px at 320x240
  for (int f = 0; f < 6; ++f) {
    INFO("frame " << f);
    const FrameExtras& x = back.frames[f].extras;
    REQUIRE(x.flag("lost"));
    CHECK(*x.flag("lost"));
    if (f == 0) {
      REQUIRE(x.number("hypotheses"));
      CHECK(*x.number("hypotheses") > 0);  // the search ran, and found no state that fits
      continue;
    }
    const std::vector<double> gaps = camera_values(x, "silhouette_gap_px");
    const double worst = std::max(gaps[0], gaps[1]);
    CHECK(worst < defaults.lost_gap_px);  // the premise: the limit before would have passed it
    CHECK(worst > floor_px);
    for (const double limit : camera_values(x, "gap_limit_px")) CHECK(limit == Approx(floor_px).epsilon(1e-6));
  }

  // Tracked into OUT: frame 0 is lost (the premise), and frame 1, with no
  // baseline, is judged by lost_gap_px; frame 0's extras are returned.
  const auto frame1_keeps_lost_gap_px = [&](const std::string& out) {
    opt.out_dir = dir / out;
    track_sequence(opt);
    const StateFile back = read_state_file(opt.out_dir / "track.json");
    REQUIRE(back.frames.size() == 6);
    REQUIRE(back.frames[0].extras.flag("lost"));
    REQUIRE(*back.frames[0].extras.flag("lost"));
    for (const double limit : camera_values(back.frames[1].extras, "gap_limit_px"))
      CHECK(limit == Approx(defaults.lost_gap_px));
    return back.frames[0].extras;
  };

  // A free base may still come in after a lost frame 0 (the rule is for a
  // fixed base): from 3 cm off (frame 1's gap was 0.6 px, and 0.13 px on
  // frame 2, when this test was written).
  opt.overrides["fix_base"] = false;
  opt.sequence.init = write_init("init-base-off-3cm.json", 0.03);
  frame1_keeps_lost_gap_px("out-free");

  // Nor does a frame 0 lost with no search (init_search "off"): the rule
  // is for a start the search found nothing for.
  opt.overrides = nlohmann::json::object();
  opt.overrides["init_search"] = "off";
  opt.sequence.init = dir / "init-base-off.json";
  const FrameExtras unsearched = frame1_keeps_lost_gap_px("out-no-search");
  REQUIRE(unsearched.number("hypotheses"));
  CHECK(*unsearched.number("hypotheses") == 0);
}

TEST_CASE("a retry that ends on the track it retried confirms it: the next frames with such gaps are not retried",
          "[tracker][tracking]") {
  // A retry limit so low that a right track is above it on most frames (a
  // floor of 0.001 px over the lowest gap of the recent frames), on the
  // 320x240 piston: each such frame's retry from the prediction ends where
  // the track from the prediction did. Without confirmation every frame
  // but those at the lowest gap is retried; with it, a confirmed retry's
  // gaps (times retry_confirmed_ratio) are a camera's limit until a frame
  // is under that camera's retry limit again, so fewer frames are retried,
  // and the tracks are as right. Measured: 8 retried without; with it 6,
  // 3 of them confirmed (frames 2, 7, 8; the gaps at 8 grew 3-9x over 7's):
  // frames 3 and 9, after a confirmation, are not retried, and frame 3's
  // gaps, under both cameras' limits, end frame 2's confirmation.
  const PistonSequence seq = piston_sequence("piston_retry_confirm", 10);
  const auto& dir = seq.dir;
  const auto& truth = seq.truth;
  const int crank = seq.crank;
  struct Count {
    int retried = 0, confirmed = 0;
  };
  const auto run = [&](double confirm_px, const std::string& name) {
    TrackRunOptions opt;
    opt.sequence.dir = dir;
    opt.out_dir = dir / name;
    opt.overrides["retry_gap_floor_px"] = 0.001;
    opt.overrides["lost_gap_ratio"] = 1.0;
    opt.overrides["lost_baseline_quantile"] = 0.0;
    opt.overrides["retry_confirm_px"] = confirm_px;
    const TrackRunSummary s = track_sequence(opt);
    CHECK(s.lost_frames == 0);
    const StateFile back = read_state_file(dir / name / "track.json");
    REQUIRE(back.frames.size() == truth.size());
    Count n;
    for (std::size_t f = 0; f < truth.size(); ++f) {
      INFO(name << " frame " << f);
      const FrameExtras& x = back.frames[f].extras;
      CHECK(std::abs(test::wrap_deg(to_state(back.frames[f]).theta[crank] - truth[f].theta[crank])) < 1.0);
      n.retried += *x.flag("retried");
      n.confirmed += *x.flag("retry_confirmed");
    }
    return n;
  };
  const Count off = run(0.0, "out-off");
  const Count on = run(0.5, "out-confirm");
  CHECK(off.confirmed == 0);
  CHECK(off.retried >= 7);  // of the 9 frames after frame 0
  CHECK(on.confirmed >= 2);
  CHECK(on.retried <= off.retried - 2);
}

TEST_CASE("leave and return: the frames without the object are lost, tracking resumes within 3 frames at another crank angle",
          "[tracker][tracking][recovery]") {
  // Frames 0-9 as the scenario moves; 10-29 the whole engine is 2 m to the
  // side (out of view); from 30 it is back with the crank 120 deg further.
  const Scenario sc = test::piston_scenario(640, 480);
  const auto dir = test::scratch("piston_leave_return");
  const int crank = sc.mechanism_model().joint_index("crank");
  REQUIRE(crank >= 0);
  test::SequenceSpec spec;
  spec.frames = 40;
  const auto away = [](int f) { return f >= 10 && f < 30; };
  spec.image_state = [crank, away](const Scenario& s, int f) {
    State st = ground_truth_state(s, f);
    if (away(f)) {
      st.T_world_base.translation().x() += 2.0;
      return st;
    }
    if (f < 30) return st;
    VecX driving(1);
    driving[0] = st.theta[crank] + 120.0 * M_PI / 180.0;
    return assemble_from_guess(s.mechanism, s.assembly, st.T_world_base, driving, "test return");
  };
  const std::vector<State> truth = test::write_sequence(dir, sc, spec);
  TrackRunOptions opt;
  opt.sequence.dir = dir;
  opt.out_dir = dir / "out";
  opt.overrides["recovery"] = true;
  const TrackRunSummary summary = track_sequence(opt);
  const StateFile back = read_state_file(dir / "out" / "track.json");
  REQUIRE(back.frames.size() == 40);
  CHECK(all_finite(back));
  int first_resumed = -1;
  double sum2 = 0.0;
  int tracked = 0;
  for (int f = 1; f < 40; ++f) {
    INFO("frame " << f);
    const bool lost = *back.frames[f].extras.flag("lost");
    if (away(f)) {
      CHECK(lost);
      // Re-detection scored its hypotheses, and tracked none: the best
      // one's colours said the engine is not there.
      CHECK(back.frames[f].extras.number("hypotheses").value_or(0) > 0);
      CHECK(back.frames[f].extras.number("candidates").value_or(-1) == 0);
      continue;
    }
    const double err = std::abs(test::wrap_deg(to_state(back.frames[f]).theta[crank] - truth[f].theta[crank]));
    if (f >= 30 && first_resumed < 0 && !lost && err < 2.0) {
      first_resumed = f;
      // The crank is 120 deg from the held state: re-detection found it,
      // tracking a candidate (the colour gate let it through).
      CHECK(back.frames[f].extras.flag("redetected").value_or(false));
      CHECK(back.frames[f].extras.number("candidates").value_or(0) >= 1);
    }
    if (!lost) {
      sum2 += err * err;
      ++tracked;
    }
    if (f < 10) CHECK_FALSE(lost);
    if (f >= 30 && !lost) CHECK(err < 5.0);  // no frame off by > 5 deg is left unflagged
  }
  REQUIRE(first_resumed >= 30);
  CHECK(first_resumed <= 32);  // within 3 frames of the return
  REQUIRE(tracked > 0);
  CHECK(std::sqrt(sum2 / tracked) < 1.0);  // rms over the tracked frames
  CHECK(summary.recovered == 1);
}

TEST_CASE("start from far: a minimal init.json with the base alone, or the crank 90 deg off, converges on frame 0",
          "[tracker][tracking][init]") {
  const PistonSequence seq = piston_sequence("piston_init_far", 5);
  const Scenario& sc = seq.sc;
  const auto& dir = seq.dir;
  const auto& truth = seq.truth;
  const int crank = seq.crank;
  std::ostringstream base;
  base.precision(17);
  base << "\"base\": {\"matrix\": [";
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) base << (r + c ? ", " : "") << truth[0].T_world_base.matrix()(r, c);
  base << "]}";
  const double crank_deg = truth[0].theta[crank] * 180.0 / M_PI;
  // Where frame 0's track must come from: the search (no value of the
  // crank to track from), the track from init.json with no search (it moved
  // the crank by less than half the search grid's 10 deg step), the track
  // from init.json though the search ran (it moved the crank farther, and
  // the candidates ended where it did), or either (90 deg off, the track
  // from init.json is lost, and its coarse-to-fine retry may already be
  // right and confident before the search runs).
  enum class From { kSearch, kInit, kInitSearched, kEither };
  struct Case {
    const char* name;
    std::string joints;  // the init's joints_deg
    From from;
  };
  const std::vector<Case> cases = {
      {"base alone", "{}", From::kSearch},
      {"crank 90 deg off", "{\"crank\": " + std::to_string(crank_deg + 90.0) + "}", From::kEither},
      {"crank 8 deg off, the other joints assembled", "{\"crank\": " + std::to_string(crank_deg + 8.0) + "}",
       From::kInitSearched},
      {"crank 3 deg off", "{\"crank\": " + std::to_string(crank_deg + 3.0) + "}", From::kInit},
  };
  for (const Case& c : cases) {
    SECTION(c.name) {
      write_text(dir / "init.json", std::string(R"({"format": "lctrack-init/1", "mechanism": "piston", )") +
                                              base.str() + ", \"joints_deg\": " + c.joints + "}");
      TrackRunOptions opt;
      opt.sequence.dir = dir;
      opt.out_dir = dir / "out";
      const TrackRunSummary summary = track_sequence(opt);
      CHECK(summary.lost_frames == 0);
      const StateFile back = read_state_file(dir / "out" / "track.json");
      REQUIRE(back.frames.size() == truth.size());
      if (c.from == From::kSearch) {
        CHECK(*back.frames[0].extras.flag("redetected"));
        CHECK(*back.frames[0].extras.number("hypotheses") == 36);
      } else if (c.from == From::kEither) {  // the lost track from init.json starts the search either way
        CHECK(*back.frames[0].extras.number("hypotheses") == 36);
        // Its coarse-to-fine retry ran first; a candidate that replaced it
        // is not the retry's track.
        CHECK(*back.frames[0].extras.flag("retried"));
        if (*back.frames[0].extras.flag("redetected")) CHECK_FALSE(*back.frames[0].extras.flag("retry_kept"));
      } else if (c.from == From::kInit) {  // the other joints assembled from the given crank, and tracked from there
        CHECK_FALSE(*back.frames[0].extras.flag("redetected"));
        CHECK(*back.frames[0].extras.number("hypotheses") == 0);
      } else if (c.from == From::kInitSearched) {
        CHECK_FALSE(*back.frames[0].extras.flag("redetected"));
        CHECK(*back.frames[0].extras.number("hypotheses") == 36);
        CHECK(*back.frames[0].extras.number("candidates") == 2);  // every candidate competes
      }
      for (std::size_t f = 0; f < truth.size(); ++f) {
        INFO("frame " << f);
        const State s = to_state(back.frames[f]);
        for (int j = 0; j < sc.mechanism.num_joints(); ++j)
          CHECK(std::abs(test::wrap_deg(s.theta[j] - truth[f].theta[j])) < 2.0);
      }
    }
  }

  SECTION("the moved-far search needs the constraints: with them off, 8 deg off is tracked from init.json alone") {
    write_text(dir / "init.json", std::string(R"({"format": "lctrack-init/1", "mechanism": "piston", )") + base.str() +
                                      ", \"joints_deg\": {\"crank\": " + std::to_string(crank_deg + 8.0) + "}}");
    TrackRunOptions opt;
    opt.sequence.dir = dir;
    opt.out_dir = dir / "out-constraints-off";
    opt.overrides["constraints"] = "off";
    track_sequence(opt);
    const StateFile back = read_state_file(opt.out_dir / "track.json");
    REQUIRE_FALSE(back.frames.empty());
    CHECK_FALSE(*back.frames[0].extras.flag("lost"));
    CHECK(*back.frames[0].extras.number("hypotheses") == 0);
  }

  SECTION("with init_search off, an init without the crank is an error naming init.json") {
    write_text(dir / "init.json", std::string(R"({"format": "lctrack-init/1", )") + base.str() + "}");
    TrackRunOptions opt;
    opt.sequence.dir = dir;
    opt.out_dir = dir / "out-off";
    opt.overrides["init_search"] = "off";
    CHECK_THROWS_WITH(track_sequence(opt),
                      Catch::Contains("init.json: joints_deg.crank: missing value of a driving joint, and tracker.init_search is \"off\""));
    CHECK_FALSE(std::filesystem::exists(dir / "out-off" / "track.json"));
  }
}

TEST_CASE("start from far: crank3 from 30 deg off in clutter is searched, though its track from init.json is confident",
          "[tracker][tracking][init]") {
  // The synth frames of bench/init_from_far.sh. Tracked from init.json
  // alone, frame 0 ended 16.4 deg off with a confidence of 0.86 (the gap
  // has no baseline on frame 0): that track moved the crank 14 deg, more
  // than half the search grid's step, so the search runs and finds it.
  const Scenario sc = test::clutter_scenario("crank3", 3, 320, 240, 5);
  synth::SynthOptions so;
  so.out = test::scratch("crank3_init_30_off");
  synth::synthesize(sc, so);
  const StateFile truth = read_state_file(so.out / "gt.json");
  const int crank = sc.mechanism_model().joint_index("crank");
  REQUIRE(crank >= 0);
  // A user's rough start, beside the sequence (whose init.json is synth's).
  const std::filesystem::path work = test::scratch("crank3_init_30_off_work");
  const std::filesystem::path init = work / "init.json";
  write_text(init, std::string(R"({"format": "lctrack-init/1", "base": {"position_m": [0, 0, 0.04], "rpy_deg": [0, 0, 0]},
                        "joints_deg": {"crank": )") +
                       std::to_string(to_state(truth.frames[0]).theta[crank] * 180.0 / M_PI + 30.0) + "}}");
  TrackRunOptions opt;
  opt.sequence.dir = so.out;
  opt.sequence.init = init;
  opt.out_dir = work / "track";
  const TrackRunSummary summary = track_sequence(opt);
  CHECK(summary.lost_frames == 0);
  const StateFile back = read_state_file(opt.out_dir / "track.json");
  REQUIRE(back.frames.size() == 3);
  CHECK(*back.frames[0].extras.number("hypotheses") == 36);
  CHECK(*back.frames[0].extras.flag("redetected"));
  for (std::size_t f = 0; f < 3; ++f) {
    INFO("frame " << f);
    const State s = to_state(back.frames[f]), t = to_state(truth.frames[f]);
    for (int j = 0; j < sc.mechanism.num_joints(); ++j) CHECK(std::abs(test::wrap_deg(s.theta[j] - t.theta[j])) < 2.0);
  }
}

TEST_CASE("lost flag: the 640x480 pantograph-free on a plain background is never flagged, its gap floor scaled to the focal length",
          "[tracker][tracking][lost]") {
  // From an exact init.json on a plain background frame 0's gap is 0, so
  // the relative limit sat at its floor while frames 1-3 were kept. With the
  // floor 0.2 px whatever the camera, frames 4-7 (gap 0.25-0.33 px, every
  // joint within 0.5 deg) were flagged lost at 640x480. As an angle (0.67
  // mrad: 0.2 px at 320x240, 0.4 px here) they are not.
  const PantographFree seq = pantograph_free_640("pantograph_free_plain", 9, true);
  const Scenario& sc = seq.sc;
  const StateFile& truth = seq.truth;
  TrackRunOptions opt;
  opt.sequence.dir = seq.dir;
  opt.out_dir = test::scratch("pantograph_free_plain_track");
  const TrackRunSummary summary = track_sequence(opt);
  CHECK(summary.lost_frames == 0);
  const StateFile back = read_state_file(opt.out_dir / "track.json");
  REQUIRE(back.frames.size() == 9);
  const double floor_px = TrackerOptions{}.lost_gap_floor_mrad * 1e-3 * sc.cameras[0].camera.K(0, 0);
  CHECK(floor_px == Approx(0.402));
  for (std::size_t f = 0; f < back.frames.size(); ++f) {
    INFO("frame " << f);
    const FrameExtras& x = back.frames[f].extras;
    CHECK_FALSE(*x.flag("lost"));
    const std::vector<double> limits = x.array("gap_limit_px").value_or(std::vector<double>{});
    CHECK(limits.size() == 2);
    for (double limit : limits) CHECK(limit >= floor_px - 1e-9);
    const State s = to_state(back.frames[f]), t = to_state(truth.frames[f]);
    for (int j = 0; j < sc.mechanism.num_joints(); ++j) CHECK(std::abs(test::wrap_deg(s.theta[j] - t.theta[j])) < 2.0);
  }
}

TEST_CASE("coarse to fine on a thin model: the pyramid levels it is too thin for are left out",
          "[tracker][tracking][pyramid]") {
  // The 640x480 pantograph-free's silhouette is about 18 px wide: 2.2 px at
  // the eighth-size level, where no pixel of a bar is wholly inside the
  // level set's Heaviside (2 eps = 3 px). Every frame after frame 1 goes
  // coarse to fine (coarse_motion_px ~ 0). With every level the eighth-size
  // rounds drag the model off and the track is lost from frame 2 on; at the
  // defaults (pyramid_min_width_px) that level is left out and every frame
  // holds.
  const PantographFree seq = pantograph_free_640("pantograph_free_coarse", 6, false);
  const Scenario& sc = seq.sc;
  const StateFile& truth = seq.truth;
  const auto worst_joint_deg = [&](const StateFile& back, std::size_t f) {
    const State s = to_state(back.frames[f]), t = to_state(truth.frames[f]);
    double worst = 0.0;
    for (int j = 0; j < sc.mechanism.num_joints(); ++j) worst = std::max(worst, std::abs(test::wrap_deg(s.theta[j] - t.theta[j])));
    return worst;
  };
  TrackRunOptions opt;
  opt.sequence.dir = seq.dir;
  opt.overrides["coarse_motion_px"] = 1e-6;
  REQUIRE(TrackerOptions{}.pyramid_min_width_px == 3.0);
  opt.out_dir = test::scratch("pantograph_free_coarse_defaults");
  CHECK(track_sequence(opt).lost_frames == 0);
  const StateFile kept = read_state_file(opt.out_dir / "track.json");
  REQUIRE(kept.frames.size() == 6);
  for (std::size_t f = 0; f < kept.frames.size(); ++f) {
    INFO("frame " << f);
    CHECK_FALSE(*kept.frames[f].extras.flag("lost"));
    CHECK(worst_joint_deg(kept, f) < 1.0);
    // Frame 1 has no motion before it to call fast; from frame 2 on the
    // half- and quarter-size levels run, not the eighth.
    CHECK(*kept.frames[f].extras.number("coarse_levels") == (f >= 2 ? 2 : 0));
  }
  // The premise: with every level the same frames are lost, far off.
  opt.overrides["pyramid_min_width_px"] = 0.0;
  opt.out_dir = test::scratch("pantograph_free_coarse_every_level");
  CHECK(track_sequence(opt).lost_frames >= 3);
  const StateFile all = read_state_file(opt.out_dir / "track.json");
  REQUIRE(all.frames.size() == 6);
  CHECK(worst_joint_deg(all, 5) > 10.0);
  CHECK(*all.frames[5].extras.number("coarse_levels") == 3);
}

TEST_CASE("a model projected entirely out of view: every frame lost, the start state kept, no NaN",
          "[tracker][tracking]") {
  const Scenario sc = test::piston_scenario(320, 240);
  const auto dir = test::scratch("piston_out_of_view");
  test::SequenceSpec spec;
  spec.frames = 4;
  spec.init_state = [](const Scenario& s) {
    State st = ground_truth_state(s, 0);
    st.T_world_base.translation().x() += 2.0;  // 2 m to the side: empty projected silhouette
    return st;
  };
  test::write_sequence(dir, sc, spec);
  TrackRunOptions opt;
  opt.sequence.dir = dir;
  opt.out_dir = dir / "out";
  const TrackRunSummary s = track_sequence(opt);
  CHECK(s.lost_frames == 4);
  const StateFile back = read_state_file(dir / "out" / "track.json");
  CHECK(all_finite(back));
  for (const StateFrame& f : back.frames) {
    CHECK(*f.extras.flag("lost"));
    CHECK((*f.extras.array("correspondences"))[0] == 0.0);
    CHECK(f.T_world_base.translation().x() == Approx(spec.init_state(sc).T_world_base.translation().x()));
  }

  // Re-detection on frames 1.. with no frame ever confident (nothing
  // learned, no last confident state): it searches around the current
  // state and finds nothing.
  opt.overrides["recovery"] = true;
  opt.out_dir = dir / "out-recovery";
  CHECK(track_sequence(opt).lost_frames == 4);
  const StateFile rec = read_state_file(dir / "out-recovery" / "track.json");
  CHECK(all_finite(rec));
  for (std::size_t f = 1; f < rec.frames.size(); ++f) CHECK(*rec.frames[f].extras.number("hypotheses") == 36);
}

}  // namespace
}  // namespace lct
