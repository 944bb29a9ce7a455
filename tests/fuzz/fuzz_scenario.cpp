/// libFuzzer harness: the scenario loader (with and without a preset) and the
/// mechanism loader, on one JSON file. The scratch folder holds the piston's
/// meshes/, so inputs that keep the seed files' mesh paths load their meshes.
#include <filesystem>

#include "scenarios/mechanism_io.hpp"
#include "scenarios/scenario.hpp"
#include "tests/fuzz/fuzz_util.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  std::error_code ec;
  std::filesystem::create_directory_symlink(LCTRACK_SOURCE_DIR "/scenarios/piston/meshes", lct::fuzz::scratch() / "meshes", ec);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path p = lct::fuzz::write_input("scenario.json", data, size);
  lct::fuzz::expect_input_error_or_success([&] { lct::load_scenario(p); });
  // The seed scenarios' preset names: the merge patch path.
  for (const char* preset : {"piston", "piston-fast"}) lct::fuzz::expect_input_error_or_success([&] { lct::load_scenario(p, preset); });
  lct::fuzz::expect_input_error_or_success([&] { lct::load_mechanism(p); });
  return 0;
}
