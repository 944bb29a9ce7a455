// The region modality (the fast profile's image side): its step search on
// a drawn two-colour image, its model points against the renderer's points
// buffer, and `track --profile fast` end to end on piston sequences rendered
// from the ground truth (which the tracker never sees).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/kinematics.hpp"
#include "tests/tracker/test_sequences.hpp"
#include "tracker/debug.hpp"
#include "tracker/region_modality.hpp"
#include "tracker/tracker.hpp"

namespace lct {
namespace {

/// 64 × 32: columns < 40 blue-ish object, the rest grey background; the
/// colour model learned from exactly that split.
struct TwoColours {
  cv::Mat image{32, 64, CV_8UC3, cv::Scalar(160, 150, 140)};
  ColourModel colours;
  TwoColours() {
    image(cv::Rect(0, 0, 40, 32)).setTo(cv::Scalar(200, 60, 30));
    cv::Mat inside(32, 64, CV_8UC1, cv::Scalar(0));
    inside(cv::Rect(0, 0, 40, 32)).setTo(255);
    colours.update(image, cv::Rect(0, 0, 64, 32), inside, 1.0);
  }
};

}  // namespace

TEST_CASE("region lines: the step from object to background, in px from the model's last object pixel",
          "[tracker][region]") {
  TwoColours t;
  std::vector<double> scratch;
  const cv::Point2d right(1.0, 0.0), left(-1.0, 0.0);
  // The last object pixel is column 39: a line from there has its step at
  // 0; from column 35, 4 px further out; from 44, 5 px further in.
  for (const auto& [x, expected] : {std::pair<double, double>{39, 0}, {35, 4}, {44, -5}, {30, 9}}) {
    const std::optional<double> s = RegionModality::find_step(t.image, t.colours, {x, 16}, right, 12, &scratch);
    INFO("start column " << x);
    REQUIRE(s);
    CHECK(*s == Approx(expected).margin(1e-12));  // a clean step: the parabola is symmetric
  }
  // Pointing the wrong way (background behind, object ahead) the best
  // split is all background or all object: no step.
  CHECK_FALSE(RegionModality::find_step(t.image, t.colours, {39, 16}, left, 12, &scratch));
  // Wholly inside the object, or leaving the image.
  CHECK_FALSE(RegionModality::find_step(t.image, t.colours, {15, 16}, right, 12, &scratch));
  CHECK_FALSE(RegionModality::find_step(t.image, t.colours, {39, 2}, cv::Point2d(0.0, -1.0), 12, &scratch));
  // line_in_image decides the same from the line's two ends.
  CHECK(RegionModality::line_in_image(t.image.size(), {39, 16}, right, 12));
  CHECK_FALSE(RegionModality::line_in_image(t.image.size(), {39, 2}, cv::Point2d(0.0, -1.0), 12));
  CHECK_FALSE(RegionModality::line_in_image(t.image.size(), {52, 16}, right, 12));  // 52 + 12 = 64: one past the edge
  CHECK(RegionModality::line_in_image(t.image.size(), {51, 16}, right, 12));
  // A noisy step: each channel ±20 grey levels at random, still split at the edge.
  cv::RNG rng(3);
  cv::Mat noisy;
  t.image.convertTo(noisy, CV_16SC3);
  cv::Mat n(noisy.size(), CV_16SC3);
  rng.fill(n, cv::RNG::UNIFORM, -20, 20);
  noisy += n;
  noisy.convertTo(noisy, CV_8UC3);
  ColourModel c;
  cv::Mat inside(32, 64, CV_8UC1, cv::Scalar(0));
  inside(cv::Rect(0, 0, 40, 32)).setTo(255);
  c.update(noisy, cv::Rect(0, 0, 64, 32), inside, 1.0);
  for (int y = 4; y < 28; y += 4) {
    const std::optional<double> s = RegionModality::find_step(noisy, c, {36, static_cast<double>(y)}, right, 12, &scratch);
    REQUIRE(s);
    CHECK(std::abs(*s - 3.0) <= 0.5);
  }
}

TEST_CASE("region lines: the model points back-projected from depth are the renderer's points, the steps at the truth within a pixel",
          "[tracker][region]") {
  Scenario sc = test::piston_scenario(320, 240);
  const State truth = ground_truth_state(sc, 0);
  test::ModelAt model(sc, truth);
  const std::vector<PinholeCamera>& cams = model.cams;
  const render::RenderOutput colour = model.render(0, test::colour_request());

  const cv::Rect roi(20, 10, 280, 220);
  const render::RenderRequest geo = test::geometry_request(roi);
  const render::RenderOutput r = model.render(0, geo);

  TrackerOptions opt = sc.tracker;
  const ModalityContext ctx{&sc.mechanism, &cams, &opt};
  RegionModality region(ctx);
  const CameraView view = model.view(0, colour.color, r);
  region.begin_round();
  REQUIRE(region.prepare(view));
  ObserveTiming timing;
  region.observe(view, &timing);
  const std::vector<RegionModality::Line>& lines = region.lines(0);
  REQUIRE(lines.size() > 50);
  int within = 0;
  for (const RegionModality::Line& l : lines) {
    const cv::Point p(static_cast<int>(l.model_px.x()) - roi.x, static_cast<int>(l.model_px.y()) - roi.y);
    const cv::Vec3f q = r.points.at<cv::Vec3f>(p);
    CHECK((l.p_link - Vec3(q[0], q[1], q[2])).norm() < 1e-5);  // float depth against float points: microns
    CHECK(l.link == static_cast<int>(r.ids.at<uint16_t>(p)) - 1);
    if (std::abs(l.offset_px) <= 1.0) ++within;
  }
  // The image is the model at this very state: nearly every step where the model has it.
  INFO(within << " of " << lines.size() << " lines within 1 px");
  CHECK(within >= 0.95 * static_cast<double>(lines.size()));

  // The verdict of a converged round reads observe()'s steps: the same as a
  // modality that samples and searches the lines itself (no observe()).
  // With the model 6 deg off the image, so that the steps vary.
  State off = truth;
  off.theta[sc.mechanism_model().joint_index("crank")] += 6.0 * M_PI / 180.0;
  test::ModelAt off_model(sc, off);
  const render::RenderOutput r_off = off_model.render(0, geo);
  const CameraView off_view = off_model.view(0, colour.color, r_off);
  const FinalRender no_render = [&r_off](int, const cv::Rect&) -> const render::RenderOutput& {
    FAIL("a converged round's verdict renders nothing");
    return r_off;
  };
  RegionModality observed(ctx), fresh(ctx);
  for (RegionModality* m : {&observed, &fresh}) {
    m->begin_round();
    REQUIRE(m->prepare(off_view));
  }
  observed.observe(off_view, &timing);
  const std::optional<CameraAgreement> reused = observed.agreement(0, true, no_render);
  const std::optional<CameraAgreement> searched = fresh.agreement(0, true, no_render);
  REQUIRE(reused);
  REQUIRE(searched);
  INFO("iou " << searched->iou << ", gap " << searched->gap_px << " px");
  CHECK(searched->iou < 0.95);  // the lines see the model off
  CHECK(reused->iou == searched->iou);
  CHECK(reused->gap_px == searched->gap_px);
}

namespace {

struct FastRun {
  TrackRunSummary summary;
  StateFile back;
  double crank_rms_deg = 0.0, crank_max_deg = 0.0;
};

FastRun track_fast(const std::filesystem::path& dir, const std::vector<State>& truth,
                   const std::filesystem::path& debug_dir = {}) {
  TrackRunOptions opt;
  opt.sequence.dir = dir;
  opt.out_dir = dir / "out";
  opt.profile = TrackProfile::kFast;
  opt.debug_dir = debug_dir;
  FastRun r;
  r.summary = track_sequence(opt);
  r.back = read_state_file(dir / "out" / "track.json");
  const Scenario sc = load_scenario(dir / "scenario.json");
  const int crank = sc.mechanism_model().joint_index("crank");
  double sum2 = 0.0;
  for (std::size_t f = 1; f < truth.size() && f < r.back.frames.size(); ++f) {
    const double e = test::wrap_deg(r.back.frames[f].joints[crank] - truth[f].theta[crank]);
    sum2 += e * e;
    r.crank_max_deg = std::max(r.crank_max_deg, std::abs(e));
  }
  r.crank_rms_deg = std::sqrt(sum2 / static_cast<double>(truth.size() - 1));
  return r;
}

}  // namespace

TEST_CASE("track --profile fast: the piston at 320x240 from a crank 3 deg off, with the region modality alone",
          "[tracker][region]") {
  const Scenario sc = test::piston_scenario(320, 240);
  const auto dir = test::scratch("piston_fast_profile");
  const std::vector<State> truth = test::write_sequence(dir, sc, test::crank_off_spec(30, 3.0));
  const FastRun r = track_fast(dir, truth, dir / "debug");
  INFO("crank rms " << r.crank_rms_deg << " deg, max " << r.crank_max_deg << ", lost " << r.summary.lost_frames);
  CHECK(r.summary.modalities == std::vector<std::string>{"region"});
  CHECK(r.back.profile == "fast");
  CHECK(r.summary.frames == 30);
  CHECK(r.summary.lost_frames == 0);
  CHECK(r.crank_rms_deg < 1.0);
  for (const StateFrame& f : r.back.frames) {
    CHECK(*f.extras.number("time_segment_ms") == 0.0);  // no level set ran
    CHECK((*f.extras.array("correspondences"))[0] > 20.0);
  }
  // --debug-dir: the region overlay of every frame and camera, its lines
  // mostly green (agreeing) on a track this close; no level-set pictures.
  for (int c = 0; c < 2; ++c) {
    for (int f = 0; f < 30; ++f) {
      char name[64];
      std::snprintf(name, sizeof(name), "region_c%d_%06d.png", c, f);
      REQUIRE(std::filesystem::exists(dir / "debug" / name));
    }
  }
  const cv::Mat overlay = cv::imread((dir / "debug" / "region_c0_000029.png").string());
  REQUIRE(overlay.size() == cv::Size(320, 240));
  cv::Mat green, red;
  cv::inRange(overlay, cv::Scalar(0, 255, 0), cv::Scalar(0, 255, 0), green);
  cv::inRange(overlay, cv::Scalar(0, 0, 255), cv::Scalar(0, 0, 255), red);
  CHECK(cv::countNonZero(green) > 40);
  CHECK(cv::countNonZero(green) > 4 * cv::countNonZero(red));
  CHECK_FALSE(std::filesystem::exists(dir / "debug" / "overlay_c0_000000.png"));
}

TEST_CASE("region overlay: a line's colour says where its step lies against the model's contour", "[tracker][region]") {
  const cv::Mat image(40, 60, CV_8UC3, cv::Scalar(50, 50, 50));
  Mechanism m;  // one link and no constraints to draw
  m.name = "one_link";
  m.links.push_back({"base", -1, SE3::Identity(), LinkRole::kTracked});
  State state;
  state.T_world_base = SE3::Identity();
  state.theta = VecX(0);
  PinholeCamera cam;
  std::vector<RegionModality::Line> lines(3);
  const double offsets[] = {0.5, -6.0, 6.0};  // agrees, inside the model, outside it
  for (int i = 0; i < 3; ++i) {
    lines[i].model_px = Eigen::Vector2d(10.0 + 20.0 * i, 20.0);
    lines[i].offset_px = offsets[i];
    lines[i].image_px = Eigen::Vector2d(10.0 + 20.0 * i, 20.0 - offsets[i]);  // the outward normal is -y
  }
  const cv::Mat out = region_overlay(image, lines, 2.0, m, state, cam);
  REQUIRE(out.size() == image.size());
  CHECK(out.at<cv::Vec3b>(20, 10) == cv::Vec3b(0, 255, 0));
  // On the segments (anti-aliased, so within a few levels of the colour):
  // to the step inside red, to the step outside blue.
  const auto near = [](const cv::Vec3b& a, const cv::Vec3b& b) {
    return std::abs(a[0] - b[0]) <= 25 && std::abs(a[1] - b[1]) <= 25 && std::abs(a[2] - b[2]) <= 25;
  };
  CHECK(near(out.at<cv::Vec3b>(23, 30), cv::Vec3b(0, 0, 255)));
  CHECK(near(out.at<cv::Vec3b>(17, 50), cv::Vec3b(255, 128, 0)));
  CHECK(out.at<cv::Vec3b>(5, 5) == cv::Vec3b(50, 50, 50));     // the image elsewhere
}

TEST_CASE("track --profile fast: an object leaving the view is flagged lost", "[tracker][region]") {
  Scenario sc = test::piston_scenario(320, 240);
  sc.tracker.solver.fix_base = false;
  const auto dir = test::scratch("piston_fast_leaving");
  const std::vector<State> truth = test::write_sequence(dir, sc, test::leaving_spec(20));
  const FastRun r = track_fast(dir, truth);
  CHECK(r.summary.lost_frames >= 3);
  CHECK_FALSE(*r.back.frames[1].extras.flag("lost"));
  CHECK(*r.back.frames.back().extras.flag("lost"));
}

TEST_CASE("track --profile fast with the level set listed on the command line is an input error naming both",
          "[tracker][region]") {
  const Scenario sc = test::piston_scenario(160, 120);
  const auto dir = test::scratch("piston_fast_conflict");
  test::SequenceSpec spec;
  spec.frames = 2;
  test::write_sequence(dir, sc, spec);
  TrackRunOptions opt;
  opt.sequence.dir = dir;
  opt.out_dir = dir / "out";
  opt.profile = TrackProfile::kFast;
  opt.overrides["modalities"] = {"silhouette"};
  CHECK_THROWS_WITH(track_sequence(opt), Catch::Matchers::Contains("command line: tracker.modalities") &&
                                             Catch::Matchers::Contains("--profile fast"));
  CHECK_FALSE(std::filesystem::exists(dir / "out" / "track.json"));
  opt.overrides["modalities"] = {"region"};  // the fast profile's own list is fine
  CHECK(track_sequence(opt).modalities == std::vector<std::string>{"region"});
}

}  // namespace lct
