/// libFuzzer harness: the track.json reader of eval: the state file, then
/// every frame's tracking fields (scenarios/track_extras.hpp).
#include <filesystem>

#include "scenarios/state_io.hpp"
#include "scenarios/track_extras.hpp"
#include "tests/fuzz/fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path p = lct::fuzz::write_input("track.json", data, size);
  lct::fuzz::expect_input_error_or_success([&] {
    const lct::StateFile track = lct::read_state_file(p);
    for (const lct::StateFrame& frame : track.frames) lct::read_track_info(frame.extras);
  });
  return 0;
}
