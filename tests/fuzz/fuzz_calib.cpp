/// libFuzzer harness: the calibration readers. Each input is read as
/// calib.yaml, as stereo_calib's intrinsics.yml (beside a valid
/// extrinsics.yml) and as its extrinsics.yml (beside valid intrinsics).
#include <filesystem>
#include <string>

#include "scenarios/calib_io.hpp"
#include "tests/fuzz/fuzz_util.hpp"

namespace {

const char* const kIntrinsics =
    "%YAML:1.0\n---\n"
    "M1: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 50., 0., 31.5, 0., 50., 23.5, 0., 0., 1. ]\n"
    "D1: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ 0., 0., 0., 0., 0. ]\n"
    "M2: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 50., 0., 31.5, 0., 50., 23.5, 0., 0., 1. ]\n"
    "D2: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ 0., 0., 0., 0., 0. ]\n";
const char* const kExtrinsics =
    "%YAML:1.0\n---\n"
    "R: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]\n"
    "T: !!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n   data: [ -0.1, 0., 0. ]\n";

std::filesystem::path write_text(const std::string& name, const std::string& text) {
  return lct::fuzz::write_input(name, reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  write_text("good_intrinsics.yml", kIntrinsics);
  write_text("good_extrinsics.yml", kExtrinsics);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto& dir = lct::fuzz::scratch();
  const std::filesystem::path calib = lct::fuzz::write_input("calib.yaml", data, size);
  lct::fuzz::expect_input_error_or_success([&] { lct::read_calib_yaml(calib); });
  const std::filesystem::path intr = lct::fuzz::write_input("intrinsics.yml", data, size);
  lct::fuzz::expect_input_error_or_success([&] { lct::read_stereo_calib(intr, dir / "good_extrinsics.yml", 64, 48); });
  const std::filesystem::path extr = lct::fuzz::write_input("extrinsics.yml", data, size);
  lct::fuzz::expect_input_error_or_success([&] { lct::read_stereo_calib(dir / "good_intrinsics.yml", extr, 64, 48, lct::CalibUnit::kMillimetre); });
  return 0;
}
