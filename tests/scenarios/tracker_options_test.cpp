// The one tree of tracker options: defaults, the JSON reader and writer
// (one key list), validation with the file and the JSON path.
#include "scenarios/tracker_options.hpp"

#include <catch2/catch.hpp>

#include "core/error.hpp"
#include "scenarios/scenario.hpp"
#include "tests/scenarios/test_util.hpp"

namespace lct {
namespace {
using Catch::Matchers::Contains;
using nlohmann::json;

std::string parse_error(const json& j) {
  try {
    parse_tracker_options(j, "seq/scenario.json", "tracker");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST_CASE("tracker options: the writer's object reads back to the same tree, every key included",
          "[scenarios][tracker_options]") {
  TrackerOptions o;
  o.solver.constraint_mode = ConstraintMode::kHard;
  o.solver.constraint_weight = 250.0;
  o.solver.fix_base = true;
  o.solver.max_iterations = 17;
  o.solver.step_tolerance = 3e-11;
  o.modalities = {"silhouette", "toy"};
  o.outer_iterations = 3;
  o.convergence_px = 0.05;
  o.threads = 1;
  o.first_frame_extra_iterations = 4;
  o.constant_velocity = false;
  o.lost_iou = 0.4;
  o.lost_gap_px = 1.1;
  o.lost_gap_ratio = 2.5;
  o.lost_gap_floor_mrad = 0.5;
  o.retry_gap_floor_px = 0.3;
  o.retry_confirm_px = 0.75;
  o.retry_confirmed_ratio = 2.0;
  o.lost_baseline_frames = 40;
  o.lost_baseline_quantile = 0.5;
  o.lost_baseline_min_frames = 3;
  o.compare_hard = true;
  o.roi_margin_px = 30;
  o.segmentation.window_px = 21;
  o.segmentation.iterations = 12;
  o.segmentation.refine_iterations = 3;
  o.segmentation.band_px = 6.5;
  o.correspondences.robust = RobustLoss::kTukey;
  o.correspondences.max_distance_px = 20.0;
  o.pyramid_levels = 1;
  o.pyramid_rounds = 6;
  o.pyramid_min_width_px = 4.5;
  o.coarse_motion_px = 3.5;
  o.coarse_rounds = 7;
  o.segmentation.near_iterations = 9;
  o.segmentation.near_stats_every = 3;
  o.segmentation.near_reinit_every = 5;
  o.init_search = InitSearch::kOff;
  o.region.line_px = 9;
  o.region.robust = RobustLoss::kTukey;
  const nlohmann::ordered_json written = tracker_options_json(o);
  std::vector<std::string> warnings;
  const TrackerOptions back = parse_tracker_options(json::parse(written.dump()), "x.json", "tracker", {}, &warnings);
  CHECK(warnings.empty());
  CHECK(tracker_options_json(back) == written);
  CHECK(back.solver.constraint_mode == ConstraintMode::kHard);
  CHECK(back.solver.max_iterations == 17);
  CHECK(back.modalities == o.modalities);
  CHECK(back.segmentation.refine_iterations == 3);
  CHECK(back.region.line_px == 9);
  CHECK(back.region.robust == RobustLoss::kTukey);
  CHECK(back.lost_gap_px == 1.1);
  CHECK(back.lost_gap_floor_mrad == 0.5);
  CHECK(back.retry_gap_floor_px == 0.3);
  CHECK(back.retry_confirm_px == 0.75);
  CHECK(back.retry_confirmed_ratio == 2.0);
  CHECK(back.lost_baseline_frames == 40);
  CHECK(back.lost_baseline_min_frames == 3);
  CHECK(back.correspondences.robust == RobustLoss::kTukey);
  CHECK(back.pyramid_levels == 1);
  CHECK(back.pyramid_rounds == 6);
  CHECK(back.pyramid_min_width_px == 4.5);
  CHECK(back.coarse_motion_px == 3.5);
  CHECK(back.coarse_rounds == 7);
  CHECK(back.segmentation.near_iterations == 9);
  CHECK(back.segmentation.near_stats_every == 3);
  CHECK(back.segmentation.near_reinit_every == 5);
  CHECK(back.init_search == InitSearch::kOff);
  CHECK(written["init_search"] == "off");
  // Keys in the file's words: the solver's three legacy keys at the top.
  CHECK(written["constraints"] == "hard");
  CHECK(written["solver"]["max_iterations"] == 17);
  CHECK(written["segmentation"]["window_px"] == 21);
}

TEST_CASE("tracker options: one default each, the value that runs today", "[scenarios][tracker_options]") {
  const TrackerOptions d;
  CHECK(d.segmentation.iterations == 20);  // the scenario files' value (the segmenter's own said 8)
  CHECK(d.solver.constraint_weight == kDefaultConstraintWeight);
  CHECK(d.solver.max_iterations == 10);
  CHECK(d.outer_iterations == 5);
  CHECK(d.extrapolation_max_ratio == 0.0);
  CHECK(d.modalities == std::vector<std::string>{"silhouette", "depth"});
  CHECK_FALSE(d.check().has_value());
  // An empty object changes nothing; a partial one only its keys.
  CHECK(tracker_options_json(parse_tracker_options(json::object(), "x", "tracker")) == tracker_options_json(d));
  const TrackerOptions p = parse_tracker_options(json{{"segmentation", {{"lambda", 0.1}}}}, "x", "tracker");
  CHECK(p.segmentation.lambda == 0.1);
  CHECK(p.segmentation.window_px == d.segmentation.window_px);
}

TEST_CASE("tracker options: a bad value names the file, the JSON path and what was expected",
          "[scenarios][tracker_options][bad_input]") {
  CHECK_THAT(parse_error(json{{"segmentation", {{"window_px", 30}}}}),
             Contains("seq/scenario.json: tracker.segmentation.window_px: expected an odd integer in [3, 4096], got 30"));
  CHECK_THAT(parse_error(json{{"solver", {{"max_iterations", 0}}}}),
             Contains("seq/scenario.json: tracker.solver.max_iterations: expected an integer >= 1"));
  CHECK_THAT(parse_error(json{{"constraint_weight", -1}}), Contains("tracker.constraint_weight: expected a finite value > 0"));
  CHECK_THAT(parse_error(json{{"constraints", "medium"}}), Contains("tracker.constraints: expected \"soft\", \"hard\" or \"off\""));
  CHECK_THAT(parse_error(json{{"correspondences", {{"robust", "cauchy"}}}}), Contains("tracker.correspondences.robust"));
  CHECK_THAT(parse_error(json{{"outer_iterations", 0}}), Contains("tracker.outer_iterations"));
  CHECK_THAT(parse_error(json{{"extrapolation_max_ratio", 1.0}}), Contains("tracker.extrapolation_max_ratio"));
  CHECK_THAT(parse_error(json{{"lost_iou", 1.5}}), Contains("tracker.lost_iou: expected an IoU in [0, 1]"));
  CHECK_THAT(parse_error(json{{"segmentation", {{"band_px", 2}}}}), Contains("tracker.segmentation.band_px"));
  CHECK_THAT(parse_error(json{{"lost_gap_px", 0}}), Contains("tracker.lost_gap_px: expected a finite value > 0 px"));
  CHECK_THAT(parse_error(json{{"lost_gap_ratio", 0.5}}), Contains("tracker.lost_gap_ratio: expected 0 (no relative limit)"));
  CHECK_THAT(parse_error(json{{"lost_gap_floor_mrad", 0}}), Contains("tracker.lost_gap_floor_mrad: expected a finite value > 0 mrad"));
  CHECK_THAT(parse_error(json{{"lost_gap_floor_mrad", -1}}), Contains("tracker.lost_gap_floor_mrad: expected a finite value > 0 mrad"));
  CHECK_THAT(parse_error(json{{"retry_gap_floor_px", 0}}), Contains("tracker.retry_gap_floor_px: expected a finite value > 0 px"));
  CHECK_THAT(parse_error(json{{"retry_confirm_px", -0.1}}),
             Contains("tracker.retry_confirm_px: expected a finite value >= 0 px (0: no confirmation), got -0.1"));
  CHECK_THAT(parse_error(json{{"retry_confirmed_ratio", 0.9}}),
             Contains("tracker.retry_confirmed_ratio: expected a finite ratio >= 1, got 0.9"));
  CHECK_THAT(parse_error(json{{"lost_baseline_frames", 0}}), Contains("tracker.lost_baseline_frames"));
  CHECK_THAT(parse_error(json{{"lost_baseline_quantile", 1.5}}), Contains("tracker.lost_baseline_quantile"));
  CHECK_THAT(parse_error(json{{"lost_baseline_frames", 10}, {"lost_baseline_min_frames", 11}}),
             Contains("tracker.lost_baseline_min_frames: expected an integer in [1, lost_baseline_frames]"));
  CHECK_THAT(parse_error(json{{"modalities", json::array()}}), Contains("tracker.modalities"));
  CHECK_THAT(parse_error(json{{"depth", {{"stride_px", 0}}}}),
             Contains("seq/scenario.json: tracker.depth.stride_px: expected an integer in [1, 4096] px, got 0"));
  CHECK_THAT(parse_error(json{{"depth", {{"weight", -1}}}}), Contains("tracker.depth.weight: expected a finite value >= 0"));
  CHECK_THAT(parse_error(json{{"depth", {{"max_grazing_deg", 95}}}}),
             Contains("tracker.depth.max_grazing_deg: expected an angle in (0, 90] degrees"));
  CHECK_THAT(parse_error(json{{"depth", {{"robust", "cauchy"}}}}), Contains("tracker.depth.robust"));
  CHECK_THAT(parse_error(json{{"region", {{"line_px", 1}}}}),
             Contains("seq/scenario.json: tracker.region.line_px: expected an integer in [2, 256] px, got 1"));
  CHECK_THAT(parse_error(json{{"region", {{"learning_rate", 0}}}}), Contains("tracker.region.learning_rate: expected a value in (0, 1]"));
  CHECK_THAT(parse_error(json{{"region", {{"agree_px", -1}}}}), Contains("tracker.region.agree_px"));
  {
    std::vector<std::string> warnings;  // a file's unknown key is a warning, with its path
    parse_tracker_options(json{{"region", {{"lines", 200}}}}, "seq/scenario.json", "tracker", {}, &warnings);
    REQUIRE(warnings.size() == 1);
    CHECK_THAT(warnings[0], Contains("tracker.region.lines"));
  }
  CHECK_THAT(parse_error(json{{"modalities", {"silhouette", "silhouette"}}}), Contains("tracker.modalities[1]"));
  CHECK_THAT(parse_error(json{{"threads", "two"}}), Contains("tracker.threads"));
  CHECK_THAT(parse_error(json{{"threads", 100000}}), Contains("tracker.threads: expected an integer in [1, 256], got 100000"));
  CHECK_THAT(parse_error(json{{"segmentation", {{"iterations", 2000000000}}}}),
             Contains("tracker.segmentation.iterations: expected an integer in [0, 1000], got 2000000000"));
  CHECK_THAT(parse_error(json{{"pyramid_levels", 7}}), Contains("tracker.pyramid_levels: expected an integer in [0, 6], got 7"));
  CHECK_THAT(parse_error(json{{"pyramid_rounds", 0}}), Contains("tracker.pyramid_rounds: expected an integer in [1, 1000]"));
  CHECK_THAT(parse_error(json{{"coarse_motion_px", -1}}), Contains("tracker.coarse_motion_px: expected a finite value >= 0 px"));
  CHECK_THAT(parse_error(json{{"pyramid_min_width_px", -0.5}}),
             Contains("tracker.pyramid_min_width_px: expected a finite value >= 0 px, got -0.5"));
  CHECK_THAT(parse_error(json{{"coarse_rounds", 0}}), Contains("tracker.coarse_rounds: expected an integer in [1, 1000]"));
  CHECK_THAT(parse_error(json{{"segmentation", {{"near_iterations", -1}}}}),
             Contains("tracker.segmentation.near_iterations: expected an integer in [0, 1000]"));
  CHECK_THAT(parse_error(json{{"segmentation", {{"near_stats_every", 0}}}}),
             Contains("tracker.segmentation.near_stats_every: expected an integer >= 1"));
  CHECK_THAT(parse_error(json{{"segmentation", {{"near_reinit_every", 0}}}}),
             Contains("tracker.segmentation.near_reinit_every: expected an integer >= 1"));
  CHECK_THAT(parse_error(json{{"init_search", "sometimes"}}),
             Contains("tracker.init_search: expected \"auto\", \"always\" or \"off\", got \"sometimes\""));
  CHECK_THAT(parse_error(json{{"recovery_hypotheses", 20000}}), Contains("tracker.recovery_hypotheses: expected an integer in [1, 10000]"));
  CHECK_THAT(parse_error(json{{"segmentation", 3}}), Contains("tracker.segmentation: expected an object"));
}

TEST_CASE("tracker options: unknown keys are warned about with their path", "[scenarios][tracker_options]") {
  std::vector<std::string> warnings;
  parse_tracker_options(json{{"segmentaton", {{"lambda", 1}}}, {"segmentation", {{"windows_px", 31}}}}, "f.json",
                        "tracker", {}, &warnings);
  REQUIRE(warnings.size() == 2);
  CHECK_THAT(warnings[0] + warnings[1], Contains("f.json: tracker.segmentaton") && Contains("tracker.segmentation.windows_px"));
}

TEST_CASE("tracker options: the replaced lost_gap_floor_px names its successor, ignored in a file, refused on the command line",
          "[scenarios][tracker_options]") {
  std::vector<std::string> warnings;
  const TrackerOptions o =
      parse_tracker_options(json{{"lost_gap_floor_px", 0.3}}, "seq/scenario.json", "tracker", {}, &warnings);
  REQUIRE(warnings.size() == 1);
  CHECK_THAT(warnings[0], Contains("seq/scenario.json: tracker.lost_gap_floor_px: replaced by lost_gap_floor_mrad") &&
                              Contains(": ignored"));
  CHECK(o.lost_gap_floor_mrad == TrackerOptions{}.lost_gap_floor_mrad);
  CHECK_THROWS_WITH(parse_tracker_options(json{{"lost_gap_floor_px", 0.3}}, "the command line", "tracker", {}, nullptr,
                                          UnknownKeys::kReject),
                    Contains("the command line: tracker.lost_gap_floor_px: replaced by lost_gap_floor_mrad"));
}

TEST_CASE("a scenario file's tracker object is the tree, checked with the scenario's file name",
          "[scenarios][tracker_options][bad_input]") {
  const Scenario piston = load_scenario(test::scenario_path("piston"));
  CHECK(piston.tracker.solver.fix_base);
  CHECK(piston.tracker.segmentation.iterations == 20);
  const std::filesystem::path dir = test::scratch("tracker_options");
  // The same scenario with an even window: the loader names this file and the path.
  const std::filesystem::path bad = dir / "scenario.json";
  save_scenario(piston, bad);
  json j = json::parse(std::ifstream(bad), nullptr, true, true);
  j["tracker"]["segmentation"]["window_px"] = 30;
  test::write_file(bad, j.dump(2));
  CHECK_THROWS_WITH(load_scenario(bad), Contains(bad.string() + ": tracker.segmentation.window_px: expected an odd integer"));
  // save_scenario writes every option, so a sequence's scenario.json shows what ran.
  const json saved = json::parse(scenario_text(piston, dir / "s.json"), nullptr, true, true);
  CHECK(saved["tracker"]["solver"]["max_iterations"] == 10);
  CHECK(saved["tracker"]["segmentation"]["refine_iterations"] == SegmentationOptions().refine_iterations);
  CHECK(saved["tracker"]["coarse_motion_px"] == TrackerOptions().coarse_motion_px);
}

}  // namespace
TEST_CASE("profiles: paper leaves the options as they are, fast puts the region modality in the silhouette's place",
          "[scenarios][tracker_options]") {
  CHECK(track_profile_from_name("paper") == TrackProfile::kPaper);
  CHECK(track_profile_from_name("fast") == TrackProfile::kFast);
  CHECK_FALSE(track_profile_from_name("Fast"));
  CHECK(std::string(track_profile_name(TrackProfile::kFast)) == "fast");
  TrackerOptions o;
  o.extrapolation_max_ratio = 0.8;
  o.outer_iterations = 4;
  const TrackerOptions paper = with_profile(o, TrackProfile::kPaper);
  CHECK(tracker_options_json(paper) == tracker_options_json(o));
  const TrackerOptions fast = with_profile(o, TrackProfile::kFast);
  CHECK(fast.modalities == std::vector<std::string>{"region", "depth"});  // depth kept, in its place
  CHECK(fast.extrapolation_max_ratio == 0.0);
  CHECK(fast.outer_iterations == 4);
  // Listed already: not twice; no silhouette listed: the region goes first.
  o.modalities = {"silhouette", "region"};
  CHECK(with_profile(o, TrackProfile::kFast).modalities == std::vector<std::string>{"region"});
  o.modalities = {"depth"};
  CHECK(with_profile(o, TrackProfile::kFast).modalities == std::vector<std::string>{"region", "depth"});
  CHECK_FALSE(with_profile(o, TrackProfile::kFast).check());
}

}  // namespace lct
