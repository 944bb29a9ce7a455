// End to end through the command line: `lctrack synth` (clutter, noise) ->
// `lctrack mesh-defects` (the tracking model with holes) -> `lctrack track`
// soft and off. The test reads gt.json; the tracker is given none of it.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <string>

#include "core/constraints.hpp"
#include "core/kinematics.hpp"
#include "scenarios/mechanism_io.hpp"
#include "scenarios/scenario.hpp"
#include "scenarios/state_io.hpp"

namespace lct {
namespace {
namespace fs = std::filesystem;

int run(const std::string& args) {
  const std::string cmd = std::string(LCTRACK_EXE) + " " + args + " > /dev/null";
  return std::system(cmd.c_str());
}

struct Errors {
  double crank_rms_deg = 0.0, deviation_mean_mm = 0.0;
  int lost = 0;
};

Errors compare(const fs::path& track, const fs::path& gt, const Mechanism& model) {
  const StateFile t = read_state_file(track), g = read_state_file(gt);
  REQUIRE(t.frames.size() == g.frames.size());
  Errors e;
  ChainData data = make_chain_data(model);
  double sum2 = 0.0, dev = 0.0;
  for (std::size_t f = 1; f < t.frames.size(); ++f) {
    const double d = std::remainder(t.frames[f].joints[0] - g.frames[f].joints[0], 2.0 * M_PI) * 180.0 / M_PI;
    sum2 += d * d;
    forward_kinematics(model, to_state(t.frames[f]), data);
    dev += constraint_deviation(model, data);
    e.lost += *t.frames[f].extras.flag("lost") ? 1 : 0;
  }
  const double n = static_cast<double>(t.frames.size() - 1);
  e.crank_rms_deg = std::sqrt(sum2 / n);
  e.deviation_mean_mm = 1e3 * dev / n;
  return e;
}

TEST_CASE("lctrack synth (clutter, noise) + mesh-defects model + lctrack track: soft within 1 deg, off deviates 10x more",
          "[tracker][tracking]") {
  const fs::path dir = fs::path(LCTRACK_TRACKER_TMP) / "cli_piston_clutter";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path scenario = fs::path(LCTRACK_SOURCE_DIR) / "scenarios/piston/scenario.json";
  const fs::path seq = dir / "seq";
  REQUIRE(run("synth --scenario " + scenario.string() + " --out " + seq.string() +
              " --frames 30 --size 320x240 --background clutter --noise 6 --seed 3") == 0);
  const fs::path model = dir / "defects" / "piston_defects.json";
  REQUIRE(run("mesh-defects --scenario " + scenario.string() + " --out " + model.string() + " --holes 6 --seed 2") == 0);
  REQUIRE(run("track --sequence " + seq.string() + " --model " + model.string() + " --out " + (dir / "soft").string()) == 0);
  REQUIRE(run("track --sequence " + seq.string() + " --model " + model.string() + " --constraints off --out " +
              (dir / "off").string()) == 0);
  const Mechanism mech = load_mechanism(model).mechanism;
  const Errors soft = compare(dir / "soft" / "track.json", seq / "gt.json", mech);
  const Errors off = compare(dir / "off" / "track.json", seq / "gt.json", mech);
  INFO("soft: crank rms " << soft.crank_rms_deg << " deg, deviation mean " << soft.deviation_mean_mm << " mm, lost "
                          << soft.lost << "; off: crank rms " << off.crank_rms_deg << " deg, deviation mean "
                          << off.deviation_mean_mm << " mm");
  CHECK(soft.crank_rms_deg < 1.0);
  CHECK(soft.deviation_mean_mm < 0.01);
  CHECK(off.deviation_mean_mm >= 10.0 * soft.deviation_mean_mm);
  CHECK(soft.lost == 0);
  // Bad input through the CLI: exit code 2.
  fs::remove(seq / "init.json");
  CHECK(WEXITSTATUS(run("track --sequence " + seq.string() + " --out " + (dir / "x").string() + " 2> /dev/null")) == 2);
}

}  // namespace
}  // namespace lct
