// offset_joint IN OUT JOINT DEGREES: writes the state file IN with joint
// JOINT offset by DEGREES on every frame but frame 0 (a deliberately wrong
// track for the gate tests). The link poses and the constraint deviation are
// recomputed from the model of SCENARIO.
//   offset_joint SCENARIO IN OUT JOINT DEGREES
#include <cstdio>
#include <exception>
#include <numbers>
#include <string>

#include "scenarios/scenario.hpp"
#include "scenarios/state_io.hpp"

int main(int argc, char** argv) {
  if (argc != 6) {
    std::fprintf(stderr, "usage: offset_joint SCENARIO IN OUT JOINT DEGREES\n");
    return 2;
  }
  try {
    const lct::Scenario sc = lct::load_scenario(argv[1]);
    lct::StateFile file = lct::read_state_file(argv[2]);
    int joint = -1;
    for (std::size_t j = 0; j < file.joints.size(); ++j) {
      if (file.joints[j] == argv[4]) joint = static_cast<int>(j);
    }
    if (joint < 0) {
      std::fprintf(stderr, "offset_joint: no joint '%s' in %s\n", argv[4], argv[2]);
      return 2;
    }
    const double offset = std::stod(argv[5]) * std::numbers::pi / 180.0;
    for (std::size_t f = 1; f < file.frames.size(); ++f) {
      lct::State s = lct::to_state(file.frames[f]);
      s.theta[joint] += offset;
      const lct::FrameExtras extras = file.frames[f].extras;
      file.frames[f] = lct::make_state_frame(sc.mechanism, s, file.frames[f].index);
      file.frames[f].extras = extras;
    }
    lct::write_state_file(file, argv[3]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "offset_joint: %s\n", e.what());
    return 1;
  }
  return 0;
}
