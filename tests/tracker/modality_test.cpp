// The tracker's modality interface, its options tree and its solver status,
// end to end on rendered sequences (the tests know the truth; the tracker
// is given none of it).
#include <catch2/catch.hpp>

#include <cstdlib>
#include <fstream>
#include <string>

#include "core/kinematics.hpp"
#include "scenarios/ground_truth.hpp"
#include "scenarios/state_io.hpp"
#include "scenarios/track_extras.hpp"
#include "tests/tracker/test_sequences.hpp"
#include "tracker/modality.hpp"
#include "tracker/tracker.hpp"

namespace lct {
namespace {
namespace fs = std::filesystem;
using Catch::Matchers::Contains;

/// The toy second modality, written against the interface alone: one known
/// point of one link observed at a given pixel per frame in one camera (an
/// external marker detector, here fed from the truth by the test), as a
/// heavily weighted point-on-ray block of its own.
class KnownPointModality final : public Modality {
 public:
  KnownPointModality(int camera, int link, const Vec3& p_link, std::vector<Eigen::Vector2d> pixels, double weight)
      : camera_(camera), link_(link), p_link_(p_link), pixels_(std::move(pixels)), sqrt_w_(std::sqrt(weight)) {}

  std::string name() const override { return "known-point"; }
  RenderNeeds render_needs() const override { return {}; }
  void begin_round() override { active_ = false; }
  bool prepare(const CameraView& view) override {
    if (view.camera != camera_ || view.frame >= static_cast<int>(pixels_.size())) return false;
    block_.ray = view.pinhole->ray_world(pixels_[view.frame]);
    return active_ = true;
  }
  void observe(const CameraView&, ObserveTiming*) override {}
  void add_residuals(int camera, SolveInput& input) override {
    if (camera != camera_ || !active_) return;
    block_.link = link_, block_.p_link = p_link_, block_.sqrt_w = sqrt_w_;
    input.blocks->push_back(&block_);
  }
  int observations(int camera) const override { return camera == camera_ && active_ ? 1 : 0; }
  std::optional<CameraAgreement> agreement(int, bool, const FinalRender&) override { return std::nullopt; }

 private:
  struct Block final : ResidualBlock {
    int link = 0;
    Vec3 p_link = Vec3::Zero();
    PluckerLine ray;
    double sqrt_w = 1.0;
    int num_rows() const override { return 3; }
    double evaluate(const ChainData& data, bool) override {
      return (sqrt_w * residual(ray, data.T_world_link[link] * p_link)).squaredNorm();
    }
    void linearize(const ChainData& data, LinkSystem& system) override {
      const Vec3 p = data.T_world_link[link] * p_link;
      Eigen::Matrix<double, 3, 6> J;  // dr/dδξ for dp = δω × p + δv
      J.leftCols<3>() = hat(ray.n) * hat(p);
      J.rightCols<3>() = -hat(ray.n);
      system.add_rows<3>(link, sqrt_w * J, Vec3(sqrt_w * residual(ray, p)));
    }
  };
  int camera_, link_;
  Vec3 p_link_;
  std::vector<Eigen::Vector2d> pixels_;
  double sqrt_w_;
  bool active_ = false;
  Block block_;
};

/// track.json without the fields that measure time.
nlohmann::json untimed(const fs::path& track) {
  nlohmann::json j = nlohmann::json::parse(std::ifstream(track));
  for (auto& f : j["frames"])
    for (const char* k : {"time_ms", "time_render_ms", "time_segment_ms", "time_correspond_ms", "time_solve_ms",
                          "time_undistort_ms", "cpu_ms"})
      f.erase(k);
  return j;
}

TrackRunSummary run_track(const fs::path& seq, const fs::path& out, nlohmann::json overrides = nlohmann::json::object()) {
  TrackRunOptions run;
  run.sequence.dir = seq;
  run.out_dir = out;
  run.overrides = std::move(overrides);
  return track_sequence(run);
}

TEST_CASE("a toy second modality added through the interface alone: its point lands on its ray, without it the track is as before",
          "[tracker][modality]") {
  const Scenario sc = test::piston_scenario(320, 240);
  const fs::path dir = test::scratch("modality_toy");
  test::SequenceSpec spec;
  spec.frames = 12;
  const std::vector<State> truth = test::write_sequence(dir / "seq", sc, spec);

  // The marker: a vertex of the crank, seen in camera 0 where it truly is.
  const int crank = sc.mechanism_model().link_index("crank");
  REQUIRE(crank >= 0);
  const Vec3 p_link = sc.link_meshes[crank].positions[sc.link_meshes[crank].positions.size() / 3].cast<double>();
  const PinholeCamera& cam0 = sc.cameras[0].camera;
  ChainData data = make_chain_data(sc.mechanism);
  std::vector<Eigen::Vector2d> pixels;
  for (const State& s : truth) {
    forward_kinematics(sc.mechanism, s, data);
    pixels.push_back(cam0.project(data.T_world_link[crank] * p_link));
  }
  register_modality("known-point", [&](const ModalityContext&) {
    return std::make_unique<KnownPointModality>(0, crank, p_link, pixels, 1e8);
  });

  const TrackRunSummary base = run_track(dir / "seq", dir / "base");
  const TrackRunSummary with =
      run_track(dir / "seq", dir / "with", {{"modalities", {"silhouette", "known-point"}}});
  REQUIRE(with.frames == 12);
  CHECK(with.lost_frames == 0);
  double worst_m = 0.0;
  for (std::size_t f = 0; f < with.track.frames.size(); ++f) {
    const StateFrame& fr = with.track.frames[f];
    forward_kinematics(sc.mechanism, to_state(fr), data);
    const double d = distance(cam0.ray_world(pixels[f]), data.T_world_link[crank] * p_link);
    worst_m = std::max(worst_m, d);
    CHECK(read_track_info(fr.extras).termination.value_or("") != "rank_deficient");
  }
  INFO("largest distance of the marker point from its ray: " << worst_m << " m");
  CHECK(worst_m < 1e-9);

  // Registered but not listed, or listed and seeing nothing (a camera it does
  // not watch): the track is the one without it, to the last digit.
  const TrackRunSummary again = run_track(dir / "seq", dir / "again");
  register_modality("known-point", [&](const ModalityContext&) {
    return std::make_unique<KnownPointModality>(5, crank, p_link, pixels, 1e8);
  });
  const TrackRunSummary blind =
      run_track(dir / "seq", dir / "blind", {{"modalities", {"silhouette", "known-point"}}});
  const nlohmann::json b = untimed(dir / "base" / "track.json");
  CHECK(untimed(dir / "again" / "track.json") == b);
  CHECK(untimed(dir / "blind" / "track.json") == b);
  CHECK(untimed(dir / "with" / "track.json") != b);
}

TEST_CASE("an unknown modality name is an input error naming the registered ones", "[tracker][modality]") {
  const Scenario sc = test::piston_scenario(160, 120);
  const fs::path dir = test::scratch("modality_unknown");
  test::SequenceSpec spec;
  spec.frames = 2;
  test::write_sequence(dir / "seq", sc, spec);
  CHECK_THROWS_WITH(run_track(dir / "seq", dir / "out", {{"modalities", {"silhouette", "sonar"}}}),
                    Contains("command line: tracker.modalities[1]: unknown modality \"sonar\"") &&
                        Contains("silhouette"));
}

int run_cli(const std::string& args, const fs::path& err) {
  const std::string cmd = std::string(LCTRACK_EXE) + " " + args + " > /dev/null 2> " + err.string();
  return WEXITSTATUS(std::system(cmd.c_str()));
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST_CASE("lctrack track: a bad tracker option exits 2 naming the file (or the flag) and the JSON path, "
          "every frame's termination is in track.json and eval counts them",
          "[tracker][bad_input]") {
  const fs::path dir = test::scratch("options_cli");
  const fs::path scenario = fs::path(LCTRACK_SOURCE_DIR) / "scenarios/piston/scenario.json";
  const fs::path seq = dir / "seq";
  REQUIRE(run_cli("synth --scenario " + scenario.string() + " --out " + seq.string() + " --frames 4 --size 160x120",
                  dir / "synth.err") == 0);
  REQUIRE(run_cli("track --sequence " + seq.string() + " --out " + (dir / "trk").string(), dir / "track.err") == 0);
  const StateFile track = read_state_file(dir / "trk" / "track.json");
  for (const StateFrame& f : track.frames) {
    const TrackFrameInfo info = read_track_info(f.extras);
    REQUIRE(info.termination);
    CHECK((*info.termination == "converged" || *info.termination == "max_iterations"));
  }
  REQUIRE(run_cli("eval --sequence " + seq.string() + " --track " + (dir / "trk" / "track.json").string() + " --out " +
                      (dir / "report.json").string(),
                  dir / "eval.err") == 0);
  const nlohmann::json report = nlohmann::json::parse(std::ifstream(dir / "report.json"));
  REQUIRE(report.contains("termination"));
  int counted = 0;
  for (const auto& [name, n] : report["termination"].items()) counted += n.get<int>();
  CHECK(counted == 3);  // frames 1..3: frame 0 is given

  CHECK(run_cli("track --sequence " + seq.string() + " --out " + (dir / "x").string() +
                    " --set segmentation.window_px=30",
                dir / "set.err") == 2);
  CHECK_THAT(read_text(dir / "set.err"), Contains("command line") && Contains("tracker.segmentation.window_px") &&
                                             Contains("odd integer"));
  // A misspelt key on the command line is an error, not a silent no-op.
  CHECK(run_cli("track --sequence " + seq.string() + " --out " + (dir / "x").string() +
                    " --set segmentaton.iterations=3",
                dir / "typo.err") == 2);
  CHECK_THAT(read_text(dir / "typo.err"), Contains("tracker.segmentaton: not a tracker option"));

  // The same option in the sequence's own scenario.json (edited: no longer
  // the file synth listed in its manifest, which goes too).
  fs::remove(seq / "manifest.json");
  nlohmann::json sj = nlohmann::json::parse(std::ifstream(seq / "scenario.json"), nullptr, true, true);
  sj["tracker"]["segmentation"]["window_px"] = 30;
  std::ofstream(seq / "scenario.json") << sj.dump(2);
  CHECK(run_cli("track --sequence " + seq.string() + " --out " + (dir / "y").string(), dir / "file.err") == 2);
  CHECK_THAT(read_text(dir / "file.err"),
             Contains((seq / "scenario.json").string() + ": tracker.segmentation.window_px: expected an odd integer in [3, 4096], got 30"));
  CHECK_FALSE(fs::exists(dir / "y" / "track.json"));
}

}  // namespace
}  // namespace lct

TEST_CASE("render needs: points-or-depth takes the points another modality renders, else the depth", "[tracker][modality]") {
  lct::RenderNeeds depth_rows;  // the depth modality's
  depth_rows.ids = true;
  depth_rows.points_or_depth = true;
  lct::RenderNeeds alone = depth_rows;
  alone = alone.resolved();
  CHECK(alone.depth);
  CHECK_FALSE(alone.points);
  CHECK_FALSE(alone.points_or_depth);

  lct::RenderNeeds with_points;  // the silhouette modality's
  with_points.ids = true;
  with_points.points = true;
  with_points |= depth_rows;
  const lct::RenderNeeds both = with_points.resolved();
  CHECK(both.points);
  CHECK_FALSE(both.depth);  // no depth buffer read back for nothing
  CHECK(both.ids);
}
