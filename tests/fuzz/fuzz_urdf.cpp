/// libFuzzer harness: the URDF importer (scenarios/urdf_import.cpp) and,
/// under it, urdfdom and TinyXML (Debian's, uninstrumented: reached by
/// mutation only). Each input is a URDF converted without writing anything;
/// package://lctrack_piston/ names the source tree's piston package, so the
/// seeds' meshes load.
#include <filesystem>

#include "scenarios/urdf_import.hpp"
#include "tests/fuzz/fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path p = lct::fuzz::write_input("robot.urdf", data, size);
  lct::UrdfImportOptions options;
  options.packages["lctrack_piston"] = std::filesystem::path(LCTRACK_SOURCE_DIR) / "scenarios/urdf/lctrack_piston";
  lct::fuzz::expect_input_error_or_success([&] { lct::convert_urdf(p, lct::fuzz::scratch() / "out/robot.json", options); });
  std::filesystem::remove(p);
  return 0;
}
