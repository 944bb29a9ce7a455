/// libFuzzer harness: the completeness manifest reader (manifest.json of a
/// synthesised sequence, scenarios/sequence_manifest.hpp), then the whole
/// check of a sequence directory holding that manifest and nothing else.
#include <filesystem>

#include "scenarios/sequence_manifest.hpp"
#include "tests/fuzz/fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path p = lct::fuzz::write_input("manifest.json", data, size);
  lct::fuzz::expect_input_error_or_success([&] { lct::read_manifest(p); });
  lct::fuzz::expect_input_error_or_success([&] { lct::check_sequence_complete(lct::fuzz::scratch()); });
  return 0;
}
