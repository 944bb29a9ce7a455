/// libFuzzer harness: the glTF 2.0 mesh loader (tinygltf, scenarios/mesh_io.hpp),
/// as a link's mesh file is loaded: an input starting with the GLB magic is
/// written as mesh.glb, any other as mesh.gltf, whose external files are
/// resolved first.
#include <cstring>
#include <filesystem>

#include "scenarios/mesh_io.hpp"
#include "tests/fuzz/fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const bool glb = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  const std::filesystem::path p = lct::fuzz::write_input(glb ? "mesh.glb" : "mesh.gltf", data, size);
  if (!glb) lct::fuzz::expect_input_error_or_success([&] { lct::mesh_dependencies(p); });
  lct::fuzz::expect_input_error_or_success([&] { lct::load_mesh(p); });
  std::filesystem::remove(p);
  return 0;
}
