/// libFuzzer harness: the OBJ, PLY and STL mesh readers (scenarios/
/// scan_formats.cpp, through load_mesh of scenarios/mesh_io.hpp). The file's
/// extension comes from what the input starts with, as a user's file would
/// be named: "ply" .ply, "solid" .stl; anything else .obj or (binary) .stl
/// by its first byte. So each seed meets its own reader and one corpus feeds
/// all three.
#include <cstring>
#include <filesystem>
#include <string>

#include "scenarios/mesh_io.hpp"
#include "tests/fuzz/fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto starts = [&](const char* magic) { return size >= std::strlen(magic) && std::memcmp(data, magic, std::strlen(magic)) == 0; };
  const std::string ext = starts("ply") ? ".ply" : starts("solid") ? ".stl" : size > 0 && data[0] % 2 ? ".obj" : ".stl";
  const std::filesystem::path p = lct::fuzz::write_input("mesh" + ext, data, size);
  lct::fuzz::expect_input_error_or_success([&] { lct::load_mesh(p); });
  std::filesystem::remove(p);
  return 0;
}
