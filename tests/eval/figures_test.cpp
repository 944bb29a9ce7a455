// The plot set of eval --plots: which figures exist with and without ground
// truth and a compare track, wrapped angle curves broken at the wrap, and
// PNGs written.
#include "eval/figures.hpp"

#include <cmath>
#include <filesystem>
#include <numbers>

#include <catch2/catch.hpp>

#include <opencv2/imgcodecs.hpp>

using namespace lct;
using namespace lct::eval;

namespace {

Mechanism one_joint() {
  Mechanism m;
  m.name = "wheel";
  m.links.push_back({"base", -1, SE3::Identity(), LinkRole::kStaticOccluder});
  m.links.push_back({"wheel", 0, SE3::Identity(), LinkRole::kTracked});
  Joint j;
  j.name = "wheel";
  j.xi << 0, 0, 1, 0, 0, 0;
  m.joints = {j};
  return m;
}

/// The wheel turning 30° per frame for 20 frames (600°: wraps twice).
StateFile turning(const Mechanism& m, double offset_deg) {
  StateFile f = make_state_file(m);
  for (int i = 0; i < 20; ++i) {
    State s;
    s.theta = VecX::Constant(1, (30.0 * i + offset_deg) * std::numbers::pi / 180.0);
    f.frames.push_back(make_state_frame(m, s, i));
  }
  return f;
}

const NamedFigure* find(const std::vector<NamedFigure>& figs, const std::string& file) {
  for (const NamedFigure& f : figs) {
    if (f.file == file) return &f;
  }
  return nullptr;
}

}  // namespace

TEST_CASE("figures with truth and a compare track, angles wrapped with breaks", "[figures]") {
  const Mechanism m = one_joint();
  const StateFile gt = turning(m, 0.0);
  Report r;
  r.track = evaluate_track(m, turning(m, 1.0), &gt, std::nullopt);
  r.compare = evaluate_track(m, turning(m, -2.0), &gt, std::nullopt);
  const std::vector<NamedFigure> figs = make_figures(r, m, "soft", "off");
  for (const char* name : {"joint_angles.png", "joint_angles_sine.png", "base_translation.png", "joint_angle_error.png",
                           "constraint_deviation.png", "constraint_deviation_soft_vs_off.png",
                           "joint_angle_error_soft_vs_off.png"}) {
    CHECK(find(figs, name) != nullptr);
  }
  CHECK(find(figs, "joint_offsets.png") == nullptr);  // no prismatic joint
  const NamedFigure* angles = find(figs, "joint_angles.png");
  REQUIRE(angles);
  REQUIRE(angles->figure.series.size() == 2);  // truth and estimate
  const plot::Series& est = angles->figure.series[1];
  int breaks = 0;
  for (double y : est.y) {
    if (std::isnan(y)) {
      ++breaks;
    } else {
      CHECK(y > -180.0);
      CHECK(y <= 180.0);
    }
  }
  CHECK(breaks == 2);  // 1° .. 571° crosses the wrap at 180° and 540°
  const NamedFigure* err = find(figs, "joint_angle_error.png");
  REQUIRE(err);
  CHECK(err->figure.series[0].y[5] == Approx(1.0));
}

TEST_CASE("without truth there are no error plots, the PNGs are written", "[figures]") {
  const Mechanism m = one_joint();
  Report r;
  r.track = evaluate_track(m, turning(m, 0.0), nullptr, std::nullopt);
  const std::vector<NamedFigure> figs = make_figures(r, m);
  CHECK(find(figs, "joint_angle_error.png") == nullptr);
  CHECK(find(figs, "joint_angles.png") != nullptr);
  const std::filesystem::path dir = std::filesystem::path(LCTRACK_TEST_TMP) / "eval_figures";
  std::filesystem::remove_all(dir);
  const auto written = write_figures(r, m, dir);
  REQUIRE(written.size() == figs.size());
  for (const auto& p : written) {
    const cv::Mat img = cv::imread(p.string());
    CHECK(img.cols == 960);
    CHECK(img.rows == 480);
  }
  std::filesystem::remove_all(dir);
}
