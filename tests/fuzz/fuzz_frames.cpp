/// libFuzzer harness: the frame reader of the tracker (scenarios/frame_io.hpp):
/// each input is read as a colour frame of a recording (any size), as one of
/// a calibrated 64×48 sequence, and as a 64×48 depth frame.
#include <filesystem>

#include "tests/fuzz/fuzz_util.hpp"
#include "scenarios/frame_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path p = lct::fuzz::write_input("000000.png", data, size);
  lct::fuzz::expect_input_error_or_success([&] { lct::read_colour_frame(p, cv::Size()); });
  lct::fuzz::expect_input_error_or_success([&] { lct::read_colour_frame(p, cv::Size(64, 48)); });
  lct::fuzz::expect_input_error_or_success([&] { lct::read_depth_frame(p, cv::Size(64, 48), "the harness's"); });
  return 0;
}
