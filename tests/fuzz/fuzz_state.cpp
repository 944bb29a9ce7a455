/// libFuzzer harness: the state loader (gt.json, init.json in either format)
/// for the piston's mechanism.
#include <filesystem>
#include <memory>

#include "scenarios/mechanism_io.hpp"
#include "scenarios/state_io.hpp"
#include "tests/fuzz/fuzz_util.hpp"

namespace {
std::unique_ptr<lct::MechanismModel> g_piston;
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_piston = std::make_unique<lct::MechanismModel>(lct::load_mechanism(LCTRACK_SOURCE_DIR "/scenarios/piston/mechanism.json"));
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path p = lct::fuzz::write_input("state.json", data, size);
  lct::fuzz::expect_input_error_or_success([&] { lct::read_state_file(p); });
  lct::fuzz::expect_input_error_or_success([&] { lct::read_initial_state(p, g_piston->mechanism); });
  return 0;
}
