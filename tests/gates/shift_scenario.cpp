// shift_scenario SCENARIO PRESET FIRST OUT: writes the scenario (with the
// preset applied; "-" for none) with its timeline started at frame FIRST, so
// that frame 0 of the new file is frame FIRST of the original and the motion,
// the hold and the occluder are the same from there on. The gates, cameras
// and ground plane are kept. Used to gate the occluded end of
// pantograph-plane (frames 485-584) without tracking the 485 frames before.
#include <cmath>
#include <cstdio>
#include <exception>
#include <numbers>
#include <string>

#include "scenarios/scenario.hpp"

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: shift_scenario SCENARIO PRESET FIRST OUT\n");
    return 2;
  }
  try {
    const std::string preset = argv[2] == std::string("-") ? "" : argv[2];
    lct::Scenario sc = lct::load_scenario(argv[1], preset);
    const int first = std::stoi(argv[3]);
    if (first < 0 || first >= sc.motion.frames) {
      std::fprintf(stderr, "shift_scenario: FIRST must be in [0, %d)\n", sc.motion.frames);
      return 2;
    }
    sc.motion.frames -= first;
    for (lct::DrivingLaw& d : sc.motion.driving) {
      d.start += d.speed_per_frame * first;
      d.phase += 2.0 * std::numbers::pi * first / d.period_frames;
      for (auto& k : d.keyframes) k.first -= first;
      if (d.hold_from_frame >= 0) d.hold_from_frame = std::max(0, d.hold_from_frame - first);
    }
    for (lct::BaseKeyframe& k : sc.motion.base_keyframes) k.frame -= first;
    lct::OccluderSpec& occ = sc.scene.occluder;
    occ.start_frame = std::max(0, occ.start_frame - first);
    if (occ.end_frame >= 0) occ.end_frame -= first;
    sc.preset.clear();
    lct::save_scenario(sc, argv[4]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "shift_scenario: %s\n", e.what());
    return 1;
  }
  return 0;
}
